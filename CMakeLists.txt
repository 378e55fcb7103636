cmake_minimum_required(VERSION 3.25)
project(boxwood VERSION 0.1 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(BOXWOOD_SANITIZE "address,undefined | thread | empty" "")
set(BOXWOOD_SANITIZE "" CACHE STRING "Sanitizers: address,undefined or thread")
option(BOXWOOD_BENCH_PROGRAMS "Build the race and benchmark programs in bench/" ON)

# Warnings are errors for the project's own code only (applied per target).
# Designated initialisers name only the members they set and leave the rest
# at their defaults, which is what they are for: GCC's missing-field warning
# would forbid exactly that, so it is off.
set(BOXWOOD_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  -Wno-missing-field-initializers -Werror)

# Fuzzing (clang): every library instrumented for libFuzzer's coverage and
# checked by ASan and UBSan; the harnesses in fuzz/ link libFuzzer itself.
option(BOXWOOD_FUZZ "Build the libFuzzer targets in fuzz/ (clang)" OFF)
if(BOXWOOD_FUZZ)
  set(BOXWOOD_SANITIZE "address,undefined")
  list(REMOVE_ITEM BOXWOOD_WARNINGS -Werror)  # GCC's build is the warnings' gate
  add_compile_options(-fsanitize=fuzzer-no-link)
  add_link_options(-fsanitize=fuzzer-no-link)
endif()

if(BOXWOOD_SANITIZE)
  add_compile_options(-fsanitize=${BOXWOOD_SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${BOXWOOD_SANITIZE})
  # GCC 12's flow analysis under the sanitizers' instrumentation reports
  # maybe-uninitialized inside libstdc++'s <regex> and <functional>: false
  # positives (the plain build, which keeps the warning, is clean).
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    list(APPEND BOXWOOD_WARNINGS -Wno-maybe-uninitialized)
  endif()
endif()

find_package(Threads REQUIRED)
find_package(TBB CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
find_package(PNG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(GTest CONFIG REQUIRED)
# OpenVDB ships its find module in a multiarch folder; it wants TBB
# found first (above).
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)

function(boxwood_target name)
  target_compile_options(${name} PRIVATE ${BOXWOOD_WARNINGS})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
endfunction()

# Every executable in build/bin, every library in build/lib (the OpenImageIO
# module is looked for beside the library that loads it).
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)

# The rooms, each a library, in dependency order (docs/ARCHITECTURE.md).
add_subdirectory(base)
add_subdirectory(core)
add_subdirectory(scenes)
add_subdirectory(store)
add_subdirectory(frontend)
add_subdirectory(imageio)
add_subdirectory(service)
add_subdirectory(bench)
add_subdirectory(cmd)

enable_testing()
add_subdirectory(tests)
add_subdirectory(fuzz)

# One test binary; every tests/test_*.cpp is part of it. Tests that run the CLI
# find it through BOXWOOD_BIN, and scene files through BOXWOOD_SOURCE_DIR.
include(GoogleTest)
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(boxwood_tests ${TEST_SOURCES})
boxwood_target(boxwood_tests)
target_link_libraries(boxwood_tests PRIVATE boxwood_frontend boxwood_imageio boxwood_service boxwood_bench_report GTest::gtest_main GTest::gmock)
# Only test_vdb_openvdb.cpp includes OpenVDB (to compare with its ray intersector).
target_link_libraries(boxwood_tests PRIVATE OpenVDB::openvdb)
target_compile_definitions(boxwood_tests PRIVATE
  BOXWOOD_BIN="$<TARGET_FILE:boxwood>"
  BOXWOOD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(boxwood_tests boxwood)
gtest_discover_tests(boxwood_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

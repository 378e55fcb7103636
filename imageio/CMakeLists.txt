# Image files. PNG through libpng; every other format through OpenImageIO, in
# a module loaded on first use (imageio/oiio_codec.h), so a process that
# writes only PNG never maps OpenImageIO's ~240 libraries.
# Shard files of split renders, compressed by zlib.
find_package(ZLIB REQUIRED)
add_library(boxwood_imageio image_io.cpp image_writer.cpp png_codec.cpp oiio_codec.cpp
  shard_file.cpp)
boxwood_target(boxwood_imageio)
target_link_libraries(boxwood_imageio PUBLIC boxwood_core PRIVATE PNG::PNG ZLIB::ZLIB ${CMAKE_DL_LIBS})
add_library(boxwood_oiio MODULE oiio_module.cpp)
boxwood_target(boxwood_oiio)
target_link_libraries(boxwood_oiio PRIVATE PkgConfig::OIIO)
add_dependencies(boxwood_imageio boxwood_oiio)
target_compile_definitions(boxwood_imageio PRIVATE
  BOXWOOD_OIIO_MODULE_NAME="$<TARGET_FILE_NAME:boxwood_oiio>"
  BOXWOOD_OIIO_MODULE_PATH="$<TARGET_FILE:boxwood_oiio>")

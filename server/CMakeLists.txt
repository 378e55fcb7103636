add_library(boxwood_frontend source.cpp image_io.cpp png_codec.cpp oiio_codec.cpp stats_json.cpp
  cli_parse.cpp)
# The bench reports live in the library so that tests can run them.
target_sources(boxwood_frontend PRIVATE bench_table.cpp bench_plot.cpp bench_ladder.cpp bench_reports.cpp)
boxwood_target(boxwood_frontend)
target_link_libraries(boxwood_frontend PUBLIC boxwood_scenes PNG::PNG nlohmann_json::nlohmann_json)
# OpenImageIO only in a module loaded on first use (server/oiio_codec.h).
add_library(boxwood_oiio MODULE oiio_module.cpp)
boxwood_target(boxwood_oiio)
target_link_libraries(boxwood_oiio PRIVATE PkgConfig::OIIO)
add_dependencies(boxwood_frontend boxwood_oiio)
target_link_libraries(boxwood_frontend PRIVATE ${CMAKE_DL_LIBS})
target_compile_definitions(boxwood_frontend PRIVATE
  BOXWOOD_OIIO_MODULE_NAME="$<TARGET_FILE_NAME:boxwood_oiio>"
  BOXWOOD_OIIO_MODULE_PATH="$<TARGET_FILE:boxwood_oiio>")
# Stores and the working set (issue 3): `build`, and stores as SOURCE.
target_link_libraries(boxwood_frontend PUBLIC boxwood_store)

add_executable(boxwood main.cpp cmd_render.cpp cmd_info.cpp)
target_sources(boxwood PRIVATE cmd_bench.cpp)
target_sources(boxwood PRIVATE cmd_build.cpp)
boxwood_target(boxwood)
target_link_libraries(boxwood PRIVATE boxwood_frontend CLI11::CLI11)

# boxwood serve (issue 6): the tile service, on cpp-httplib through pkg-config.
# render_request is shared by `render` and `serve`.
target_sources(boxwood_frontend PRIVATE render_request.cpp)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
set(VIEWER_FILES index.html viewer.js viewer.css)
list(TRANSFORM VIEWER_FILES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/viewer/ OUTPUT_VARIABLE VIEWER_PATHS)
list(JOIN VIEWER_FILES "," VIEWER_LIST)
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cpp
  COMMAND ${CMAKE_COMMAND} -DDIR=${CMAKE_CURRENT_SOURCE_DIR}/viewer -DFILES=${VIEWER_LIST}
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cpp -P ${CMAKE_CURRENT_SOURCE_DIR}/viewer/embed.cmake
  DEPENDS ${VIEWER_PATHS} ${CMAKE_CURRENT_SOURCE_DIR}/viewer/embed.cmake
  COMMENT "Embedding the viewer")
add_library(boxwood_service
  tile_math.cpp etag.cpp tile_cache.cpp render_gate.cpp task_queue.cpp metrics.cpp
  scene_registry.cpp http_util.cpp http_service.cpp routes_api.cpp routes_images.cpp
  routes_static.cpp routes_editor.cpp ${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cpp)
boxwood_target(boxwood_service)
target_link_libraries(boxwood_service PUBLIC boxwood_frontend PkgConfig::HTTPLIB)
target_sources(boxwood PRIVATE cmd_serve.cpp)
target_link_libraries(boxwood PRIVATE boxwood_service)

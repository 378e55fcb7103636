# The HTTP tile service (`boxwood serve`), on cpp-httplib through pkg-config.
# The viewer's files are compiled in, so the binary serves it from anywhere.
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
  scene_registry.cpp store_copy_edit.cpp http_util.cpp http_service.cpp routes_api.cpp routes_images.cpp
  routes_static.cpp routes_editor.cpp ${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cpp)
boxwood_target(boxwood_service)
target_link_libraries(boxwood_service PUBLIC boxwood_frontend boxwood_imageio PkgConfig::HTTPLIB)

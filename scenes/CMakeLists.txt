# builtin:teapot needs no file: the patch data is compiled in.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/teapot.bpt TEAPOT_BPT)
configure_file(src/teapot_data.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/teapot_data.cpp @ONLY)

add_library(boxwood_scenes src/scene_json.cpp src/city.cpp src/builtin.cpp src/bpt.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/teapot_data.cpp)
boxwood_target(boxwood_scenes)
target_link_libraries(boxwood_scenes PUBLIC boxwood_core nlohmann_json::nlohmann_json)

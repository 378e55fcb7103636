add_library(boxwood_scenes src/scene_json.cpp src/city.cpp src/builtin.cpp)
boxwood_target(boxwood_scenes)
target_link_libraries(boxwood_scenes PUBLIC boxwood_core nlohmann_json::nlohmann_json)

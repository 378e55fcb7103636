add_library(boxwood_frontend source.cpp image_io.cpp stats_json.cpp cli_parse.cpp)
boxwood_target(boxwood_frontend)
target_link_libraries(boxwood_frontend PUBLIC boxwood_scenes PkgConfig::OIIO nlohmann_json::nlohmann_json)

add_executable(boxwood main.cpp cmd_render.cpp cmd_info.cpp)
boxwood_target(boxwood)
target_link_libraries(boxwood PRIVATE boxwood_frontend CLI11::CLI11)

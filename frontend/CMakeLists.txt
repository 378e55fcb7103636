# What the command line, the tile service and the bench reports share: opening
# a SOURCE, turning a request into a view and render settings, renders made in
# bands of rows, the stats JSON, and parsing compound values ("WxH", "X,Y,Z",
# "I/N").
add_library(boxwood_frontend source.cpp render_request.cpp band_render.cpp stats_json.cpp
  parse_values.cpp)
boxwood_target(boxwood_frontend)
target_link_libraries(boxwood_frontend PUBLIC boxwood_scenes boxwood_store nlohmann_json::nlohmann_json)

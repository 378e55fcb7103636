# The node store and the working set. SQLite stays inside this library: its
# headers declare no SQLite types.
add_library(boxwood_store
  build_store.cpp cluster_plan.cpp counts_json.cpp crc32.cpp meta.cpp node_store.cpp record.cpp
  sqlite_db.cpp store_writer.cpp working_set.cpp access_trace_file.cpp
  store_edit.cpp)  # the structure editor's writes, apart from the reader and the builder
boxwood_target(boxwood_store)
target_link_libraries(boxwood_store PUBLIC boxwood_core nlohmann_json::nlohmann_json
  PRIVATE SQLite::SQLite3)

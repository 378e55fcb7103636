#include "frontend/source.h"

#include <fstream>
#include <stdexcept>

#include "scenes/builtin.h"
#include "scenes/scene_json.h"
#include "store/node_store.h"
#include "store/working_set.h"

namespace boxwood {

bool is_sqlite_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char head[16] = {};
  in.read(head, 16);
  return in.gcount() == 16 && std::string(head, 16) == std::string("SQLite format 3\0", 16);
}

Scene load_scene_source(const std::string& source, GraphSink* sink) {
  const std::string builtin = "builtin:";
  return source.rfind(builtin, 0) == 0 ? load_builtin(source.substr(builtin.size()), sink)
                                       : load_scene_file(source, sink);
}

Scene open_source(const std::string& source, const WorkingSetOptions& cache) {
  // A store by content, or by name (so that a damaged one says it is damaged
  // rather than failing as a scene file).
  bool named_store = source.size() > 3 && source.compare(source.size() - 3, 3, ".db") == 0;
  if (is_sqlite_file(source) || named_store) return open_store(source, cache);
  Scene s = load_scene_source(source);
  // The graph is in memory; the working set keeps its expansions.
  s.nodes = std::make_shared<WorkingSet>(s.nodes, cache);
  return s;
}

}  // namespace boxwood

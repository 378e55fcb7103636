#include "server/source.h"

#include <fstream>
#include <stdexcept>

#include "scenes/src/builtin.h"
#include "scenes/src/scene_json.h"

namespace boxwood {

namespace {

bool is_sqlite(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char head[16] = {};
  in.read(head, 16);
  return in.gcount() == 16 && std::string(head, 16) == std::string("SQLite format 3\0", 16);
}

}  // namespace

Scene open_source(const std::string& source, const SourceOptions&) {
  const std::string builtin = "builtin:";
  if (source.rfind(builtin, 0) == 0) return load_builtin(source.substr(builtin.size()));
  if (is_sqlite(source))
    throw std::runtime_error(source + ": node stores are not supported by this build yet");
  return load_scene_file(source);
}

}  // namespace boxwood

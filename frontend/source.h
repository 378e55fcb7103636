// SOURCE on the command line: a scene file, a store, or builtin:NAME.
#pragma once
#include <string>

#include "core/scene.h"

namespace boxwood {

struct SourceOptions {
  double cache_mb = 0;  // working-set budget; 0: unlimited
  // False re-expands procedural surfaces for every ray (WorkingSetOptions).
  bool keep_expansions = true;
};

// Throws std::runtime_error (SceneError, StoreError) with a one-line reason.
// A store is told by its content (the SQLite magic) or a .db name.
Scene open_source(const std::string& source, const SourceOptions& options);

// True when `path` is a file starting with SQLite's magic.
bool is_sqlite_file(const std::string& path);

}  // namespace boxwood

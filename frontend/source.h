// SOURCE on the command line: a scene file, a store, or builtin:NAME.
#pragma once
#include <string>

#include "core/builder.h"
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

// A scene file or builtin:NAME, built into memory or streamed into `sink`
// (what `boxwood build` stores). Throws SceneError.
Scene load_scene_source(const std::string& source, GraphSink* sink = nullptr);

// True when `path` is a file starting with SQLite's magic.
bool is_sqlite_file(const std::string& path);

}  // namespace boxwood

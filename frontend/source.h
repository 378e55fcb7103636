// SOURCE on the command line: a scene file, a store, or builtin:NAME.
#pragma once
#include <string>

#include "core/builder.h"
#include "core/scene.h"
#include "store/working_set.h"

namespace boxwood {

// Throws std::runtime_error (SceneError, StoreError) with a one-line reason.
// A store is told by its content (the SQLite magic) or a .db name. Its nodes,
// or a scene's expansions, come through a working set with these options.
Scene open_source(const std::string& source, const WorkingSetOptions& cache);

// A scene file or builtin:NAME, built into memory or streamed into `sink`
// (what `boxwood build` stores). Throws SceneError.
Scene load_scene_source(const std::string& source, GraphSink* sink = nullptr);

// True when `path` is a file starting with SQLite's magic.
bool is_sqlite_file(const std::string& path);

}  // namespace boxwood

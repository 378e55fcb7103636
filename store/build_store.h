// `boxwood build` as one atomic step: a store is written to a temporary file
// beside its destination, synced, and renamed over the destination only when
// complete, so a failed or killed build leaves the destination as it was.
#pragma once
#include <functional>
#include <string>

#include "store/store_writer.h"

namespace boxwood {

struct BuildResult {
  StoreLayout layout;
  NodeCounts counts;
  uint64_t file_bytes = 0;
};

// `make` builds the scene streaming into the sink it is given (set it on the
// GraphBuilder; SceneReader and load_builtin take one) and returns the scene.
// Throws (StoreError, or whatever `make` throws) leaving `dest` untouched.
BuildResult build_store(const std::string& dest, const std::function<Scene(GraphSink&)>& make,
                        const StoreWriteOptions& options = {});

}  // namespace boxwood

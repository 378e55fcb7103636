// The meta table (docs/STORE.md): everything about a scene but its nodes.
// Values are JSON text, written shortest-round-trip so doubles come back bit
// for bit; the root edge is binary, with its checksum.
#pragma once
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/scene.h"

namespace boxwood {

// How the store is laid out, recorded beside the scene.
struct StoreLayout {
  uint64_t cluster_target_bytes = 0;
  uint64_t clusters = 0;
  uint64_t nodes = 0;
};

using MetaRows = std::vector<std::pair<std::string, std::string>>;

// The rows for `scene`, whose root edge (its child a stored id) is `root`.
MetaRows meta_rows(const Scene& scene, const Edge& root, const StoreLayout& layout);

// The scene described by the rows, without nodes (Scene::nodes is empty).
// Throws StoreError naming `what` for a missing or malformed value, and for a
// format or version this build does not read.
Scene scene_from_meta(const std::map<std::string, std::string>& rows, const std::string& what,
                      StoreLayout* layout = nullptr);

}  // namespace boxwood

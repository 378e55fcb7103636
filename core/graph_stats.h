// Counts over the DAG below a root: what is stored against what is instanced.
#pragma once
#include "core/scene.h"

namespace boxwood {

// Walks every distinct node once (memoised), so it is linear in the stored
// size however large the instanced tree. Throws std::runtime_error on a cycle.
NodeCounts count_nodes(NodeSource& nodes, NodeId root);

// The world-space axis-aligned bounds of the scene's root box.
void scene_bounds(const Scene& scene, Vec3* lo, Vec3* hi);

}  // namespace boxwood

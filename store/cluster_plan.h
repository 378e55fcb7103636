// How a batch of nodes is laid out in clusters (docs/STORE.md): treelets taken
// top-down, breadth-first, each filled up to a target size in bytes, so that
// one read brings a node with the levels below it a ray visits next.
#pragma once
#include <cstdint>
#include <vector>

#include "core/node.h"

namespace boxwood {

// Clusters for every node `graph` holds, each the ids of its nodes in slot
// order, starting with `top` (one of them, or kNoNode). Every held id is in
// exactly one cluster, of at most kMaxSlots nodes.
std::vector<std::vector<NodeId>> plan_clusters(const MemoryGraph& graph, NodeId top,
                                               uint64_t target_bytes);

}  // namespace boxwood

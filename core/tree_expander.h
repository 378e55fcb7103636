// A procedural tree, after the MAGI trees the paper cites: a branch is a trunk
// segment with three smaller branches at its tip (leaves at the last level).
// A branch is a deferred node named by (seed, depth, variant); its children
// come in three variants, so equal sub-branches share one description and one
// cached expansion, however many times they occur in the tree.
#pragma once
#include "core/builder.h"
#include "core/expander.h"

namespace boxwood {

struct TreeParams {
  uint32_t seed = 1;
  int depth = 6;                // levels of branching, 0..10
  uint32_t bark = 0, leaf = 0;  // materials
};

// A tree standing on z = 0 in its definition frame, one unit tall at its
// trunk's first segment (scale it by reference).
Part add_tree(GraphBuilder& builder, const TreeParams& p);

void register_tree_expander();

}  // namespace boxwood

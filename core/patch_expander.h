// A bicubic patch as a deferred node: its 16 control points in the node's own
// frame are the parameters. Expanding a sub-patch splits it in four (de
// Casteljau) and records the four children compactly (core/patch_record.h):
// their boxes, how flat each is, and the control points and corner grid they
// are cut from. The search (core/patch_search.h) stops splitting where a child is
// flat to within --tol pixel footprints at the ray's distance and meets the
// ray on its flat piece (core/patch_piece.h).
#pragma once
#include <cstdint>

#include "core/bezier.h"
#include "core/builder.h"
#include "core/expander.h"
#include "core/patch_record.h"

namespace boxwood {

// Past this many splits a sub-patch is taken as flat whatever its deviation.
constexpr int kMaxPatchDepth = 24;

// The deferred node of `patch` (given in the node's frame) at `depth` splits.
Node patch_node(const BezierPatch& patch, uint32_t material, int depth);

// Adds a patch given in its definition's frame, fitted in a tight box.
Part add_patch(GraphBuilder& builder, const BezierPatch& patch, uint32_t material);

// Registers the patch expander (idempotent).
void register_patch_expander();

// The node holding record r (its bytes in `params`): what the expander makes
// and the working set caches. is_patch_expansion: n is one.
Node patch_expansion_node(const PatchRecord& r, uint32_t material);
bool is_patch_expansion(const Node& n);

// Makes `out` the deferred node of child q of the expansion node `n` (its net
// in the expansion's frame), reusing out's memory: what the working set is
// asked to expand when a search first needs the child's own split.
void patch_child_node(const Node& n, int q, Node* out);

}  // namespace boxwood

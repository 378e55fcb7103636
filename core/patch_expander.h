// A bicubic patch as a deferred node: its 16 control points in the node's own
// frame are the parameters; expanding it splits it in four (de Casteljau), each
// sub-patch in its own tight oriented box. The search stops at a sub-patch once
// its box is under --tol pixels and takes it for a point-box with the surface's
// analytic normal; this keeps no gaps between neighbours at any mix of depths,
// since every box holds its piece of the surface.
#pragma once
#include "core/bezier.h"
#include "core/builder.h"
#include "core/expander.h"

namespace boxwood {

// Past this many splits a sub-patch becomes a true terminal point-box.
constexpr int kMaxPatchDepth = 24;

// The deferred node of `patch` (given in the node's frame) at `depth` splits.
Node patch_node(const BezierPatch& patch, uint32_t material, int depth);

// Adds a patch given in its definition's frame, fitted in a tight box.
Part add_patch(GraphBuilder& builder, const BezierPatch& patch, uint32_t material);

// Registers the patch expander (idempotent).
void register_patch_expander();

}  // namespace boxwood

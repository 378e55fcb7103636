// A set of bicubic patches (a .bpt file) as one part: each patch a deferred
// node in its own tight box (core/patch_expander.h), the patches under a
// hierarchy of boxes built by the surface-area cost model, so that a ray tests
// a few groups rather than every patch.
#pragma once
#include <span>

#include "core/bezier.h"
#include "core/builder.h"

namespace boxwood {

// Throws std::invalid_argument for an empty set or a non-finite control point.
Part add_patch_set(GraphBuilder& builder, std::span<const BezierPatch> patches, uint32_t material);

}  // namespace boxwood

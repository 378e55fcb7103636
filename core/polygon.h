// A convex planar polygon as one flat terminal box: the polygon's bounding
// rectangle plus a half-plane bound for each side that is not a side of the
// rectangle (the paper's figure 7: a triangle is a box and two bounds).
#pragma once
#include <span>

#include "core/node.h"

namespace boxwood {

// The terminal for the points in order (normal by the right-hand rule), and
// the map from the points' frame to the node's centred frame. Throws
// std::invalid_argument when the polygon is degenerate, not planar or not convex.
// `widen` grows the rectangle and every bound outward by that distance: meshes
// pass the rounding error of building a polygon's frame from large
// coordinates, so neighbours built in other frames overlap by it, not crack.
Node polygon_node(std::span<const Vec3> points, uint32_t material, Affine* def_to_node,
                  double* area, double widen = 0);

}  // namespace boxwood

// The paper's one primitive: a rectangular parallelepiped centred in its own
// frame with faces at ±h. One half-extent may be 0 (a flat box: an exact
// rectangle); extra half-planes inside the flat face make it an exact convex
// polygon (figure 7).
#pragma once
#include <span>

#include "core/ray.h"

namespace boxwood {

struct Interval {
  double t0 = kInfinity, t1 = -kInfinity;
};

// Slab test: the part of [tmin, tmax] where the ray is inside the closed box.
// Never produces NaN (a zero direction component is handled on its own), and the
// far end is widened by a rounding bound so that rays through shared faces,
// edges and corners of adjacent boxes are never lost between them.
bool slab_test(Vec3 half, const Ray& r, double tmin, double tmax, Interval* out);

// The flat axis of a box (the one with half-extent 0), or -1.
inline int flat_axis(Vec3 half) {
  return half.z == 0 ? 2 : (half.y == 0 ? 1 : (half.x == 0 ? 0 : -1));
}

// a·u + b·v ≤ c in the flat face's coordinates u = axis (k+1)%3, v = (k+2)%3.
struct HalfPlane {
  double a = 0, b = 0, c = 0;
};

// True when (u, v) is inside every half-plane, with a tolerance of a few
// roundings so that polygons sharing an edge leave no crack between them.
bool inside_bounds(std::span<const HalfPlane> bounds, double u, double v);

}  // namespace boxwood

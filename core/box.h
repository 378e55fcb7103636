// The paper's one primitive: a rectangular parallelepiped centred in its own
// frame with faces at ±h. One half-extent may be 0 (a flat box: an exact
// rectangle); extra half-planes inside the flat face make it an exact convex
// polygon (figure 7).
#pragma once
#include <cmath>
#include <span>
#include <utility>

#include "core/ray.h"

namespace boxwood {

struct Interval {
  double t0 = kInfinity, t1 = -kInfinity;
};

// A ray prepared for slab tests: the reciprocals of its direction, once for
// any number of boxes (a VDB leaf's cells are tested by the dozen).
struct SlabRay {
  Vec3 o, inv;
  bool parallel[3];  // a zero direction component: handled on its own
  explicit SlabRay(const Ray& r) : o(r.o) {
    for (int a = 0; a < 3; ++a) {
      parallel[a] = r.d[a] == 0.0;
      inv[a] = parallel[a] ? 0.0 : 1.0 / r.d[a];
    }
  }
};

// Slab test: the part of [tmin, tmax] where the ray is inside the closed box
// [lo, hi]. Never produces NaN (a zero direction component is handled on its
// own), and the far end is widened by a rounding bound so that rays through
// shared faces, edges and corners of adjacent boxes are never lost between them.
inline bool slab_test(Vec3 lo, Vec3 hi, const SlabRay& r, double tmin, double tmax, Interval* out) {
  double t0 = tmin, t1 = tmax;
  for (int a = 0; a < 3; ++a) {
    if (r.parallel[a]) {
      // Parallel to this slab: inside it for all t, or never.
      if (r.o[a] < lo[a] || r.o[a] > hi[a]) return false;
      continue;
    }
    double tn = (lo[a] - r.o[a]) * r.inv[a], tf = (hi[a] - r.o[a]) * r.inv[a];
    if (tn > tf) std::swap(tn, tf);
    // Each of tn, tf carries at most three roundings; widen so that a ray that
    // touches the box exactly is never rejected by rounding.
    tn -= std::fabs(tn) * 2 * gamma(3);
    tf += std::fabs(tf) * 2 * gamma(3);
    if (tn > t0) t0 = tn;
    if (tf < t1) t1 = tf;
    if (t0 > t1) return false;
  }
  out->t0 = t0;
  out->t1 = t1;
  return true;
}

// The same for the box of a node's own frame, faces at ±half.
inline bool slab_test(Vec3 half, const Ray& r, double tmin, double tmax, Interval* out) {
  return slab_test(-half, half, SlabRay(r), tmin, tmax, out);
}

// The flat axis of a box (the one with half-extent 0), or -1.
inline int flat_axis(Vec3 half) {
  return half.z == 0 ? 2 : (half.y == 0 ? 1 : (half.x == 0 ? 0 : -1));
}

// a·u + b·v ≤ c in the flat face's coordinates u = axis (k+1)%3, v = (k+2)%3.
struct HalfPlane {
  double a = 0, b = 0, c = 0;
};

// True when (u, v) is inside every half-plane, with a tolerance of a few
// roundings so that polygons sharing an edge leave no crack between them;
// eu, ev bound the error of (u, v) itself (a hit point's rounding).
bool inside_bounds(std::span<const HalfPlane> bounds, double u, double v, double eu = 0,
                   double ev = 0);

}  // namespace boxwood

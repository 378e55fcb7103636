#include "core/box.h"

#include <cmath>

namespace boxwood {

bool slab_test(Vec3 half, const Ray& r, double tmin, double tmax, Interval* out) {
  double t0 = tmin, t1 = tmax;
  for (int a = 0; a < 3; ++a) {
    double o = r.o[a], d = r.d[a], h = half[a];
    if (d == 0.0) {
      // Parallel to this slab: inside it for all t, or never.
      if (o < -h || o > h) return false;
      continue;
    }
    double inv = 1.0 / d;
    double tn = (-h - o) * inv, tf = (h - o) * inv;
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

bool inside_bounds(std::span<const HalfPlane> bounds, double u, double v) {
  for (const HalfPlane& hp : bounds) {
    double au = hp.a * u, bv = hp.b * v;
    double slack = (std::fabs(au) + std::fabs(bv) + std::fabs(hp.c)) * gamma(4);
    if (au + bv > hp.c + slack) return false;
  }
  return true;
}

}  // namespace boxwood

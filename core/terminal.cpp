#include "core/terminal.h"

#include <cmath>

#include "core/vdb_leaf.h"

namespace boxwood {

bool intersect_terminal(const Node& n, const Ray& r, double tmin, double tmax, double* t) {
  int k = flat_axis(n.half);
  if (k < 0) {
    if (is_voxel_cell(n)) return intersect_voxel_cell(n, r, tmin, tmax, t);
    Interval iv;
    if (!slab_test(n.half, r, -kInfinity, kInfinity, &iv)) return false;
    if (iv.t0 < tmin || iv.t0 > tmax) return false;
    *t = iv.t0;
    return true;
  }
  if (r.d[k] == 0.0) return false;
  double th = -r.o[k] / r.d[k];
  if (!(th >= tmin && th <= tmax)) return false;
  int ku = (k + 1) % 3, kv = (k + 2) % 3;
  double u = r.o[ku] + th * r.d[ku], v = r.o[kv] + th * r.d[kv];
  // u and v carry the rounding of the plane distance and of one fused step,
  // and the error the ray brought from the frames above it: some roundings of
  // its origin's largest coordinate per frame, which the plane distance
  // carries along the face by |d_u / d_k|. Without it, rays aimed at a
  // shared edge through several frames slip between both sides.
  double carried = max_component(abs(r.o)) * gamma(64);
  double inv = 1 / std::fabs(r.d[k]);
  double slope_u = std::fabs(r.d[ku]) * inv, slope_v = std::fabs(r.d[kv]) * inv;
  double eu = (std::fabs(r.o[ku]) + std::fabs(th * r.d[ku])) * gamma(4) + carried * (1 + slope_u);
  double ev = (std::fabs(r.o[kv]) + std::fabs(th * r.d[kv])) * gamma(4) + carried * (1 + slope_v);
  if (std::fabs(u) > n.half[ku] + eu || std::fabs(v) > n.half[kv] + ev) return false;
  if (!inside_bounds(n.bounds, u, v, eu, ev)) return false;
  *t = th;
  return true;
}

Vec3 surface_normal(const Node& n, const Ray& r, double t) {
  return is_refined_cell(n) ? voxel_cell_normal(n, r.at(t)) : n.normal;
}

double terminal_uncertainty(const Node& n, const Ray& r) {
  return is_voxel_cell(n) ? 2 * length(n.half) / length(r.d) : 0.0;
}

Vec3 geometric_normal(const Node& n) {
  int k = flat_axis(n.half);
  if (k < 0) return n.normal;
  Vec3 g;
  g[k] = n.normal[k] < 0 ? -1.0 : 1.0;
  return g;
}

}  // namespace boxwood

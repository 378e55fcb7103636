#include "core/terminal.h"

#include <cmath>
#include <vector>

#include "core/trace.h"
#include "core/vdb_fog.h"
#include "core/vdb_surface.h"

namespace boxwood {

const char* terminal_kind_name(TerminalKind k) {
  switch (k) {
    case TerminalKind::Box:
      return "box";
    case TerminalKind::NormalPlane:
      return "normal plane";
    case TerminalKind::VoxelCells:
      return "voxel block";
    case TerminalKind::FogBrick:
      return "fog block";
  }
  return "unknown";
}

std::string check_terminal(const Node& n) {
  switch (n.terminal) {
    case TerminalKind::Box:
      if (!n.params.empty()) return "a box terminal with parameters";
      return "";
    case TerminalKind::NormalPlane:
      if (flat_axis(n.half) < 0) return "a normal plane on a box that is not flat";
      if (n.params.size() != kNormalPlaneParams)
        return "a terminal's normal plane has " + std::to_string(n.params.size()) +
               " numbers, not " + std::to_string(kNormalPlaneParams);
      return "";
    case TerminalKind::VoxelCells:
      return check_voxel_block(n);
    case TerminalKind::FogBrick:
      return check_fog_block(n);
  }
  return "an unknown terminal kind";
}

bool intersect_terminal(const Node& n, const Ray& r, double tmin, double tmax, uint64_t path,
                        uint64_t exclude, TerminalHit* hit) {
  hit->part = 0;
  switch (n.terminal) {
    case TerminalKind::Box:
    case TerminalKind::NormalPlane:
      return path != exclude && intersect_terminal(n, r, tmin, tmax, &hit->t);
    case TerminalKind::VoxelCells:
      return intersect_voxel_block(n, r, tmin, tmax, path, exclude, &hit->t, &hit->part);
    case TerminalKind::FogBrick:
      return false;
  }
  return false;
}

bool intersect_terminal(const Node& n, const Ray& r, double tmin, double tmax, double* t) {
  int k = flat_axis(n.half);
  if (k < 0) {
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

void set_normal_plane(Node& n, std::span<const Vec3> corners, std::span<const Vec3> normals) {
  int k = flat_axis(n.half);
  if (k < 0 || corners.size() < 3 || corners.size() != normals.size()) return;
  // Least squares for (n0, gu, gv), one normal component at a time: the
  // normal equations AᵀA x = Aᵀb with rows (1, u, v), solved by Cramer's rule.
  double m[3][3] = {}, rhs[3][3] = {};
  for (size_t i = 0; i < corners.size(); ++i) {
    double row[3] = {1, corners[i][(k + 1) % 3], corners[i][(k + 2) % 3]};
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) m[a][b] += row[a] * row[b];
      for (int c = 0; c < 3; ++c) rhs[c][a] += row[a] * normals[i][c];
    }
  }
  auto det3 = [](const double a[3][3]) {
    return a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
           a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
           a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
  };
  double det = det3(m);
  double scale = m[1][1] * m[2][2];  // the face's extent, squared twice
  if (!(std::fabs(det) > 1e-12 * scale * m[0][0])) return;
  std::vector<double> q(kNormalPlaneParams);
  for (int c = 0; c < 3; ++c)
    for (int j = 0; j < 3; ++j) {
      double a[3][3];
      for (int r = 0; r < 3; ++r)
        for (int s = 0; s < 3; ++s) a[r][s] = s == j ? rhs[c][r] : m[r][s];
      q[3 * static_cast<size_t>(j) + static_cast<size_t>(c)] = det3(a) / det;
    }
  n.params = std::move(q);
  n.terminal = TerminalKind::NormalPlane;
}

namespace {

// The normal plane's value at local point p (unit length).
Vec3 normal_plane_at(const Node& n, Vec3 p) {
  int k = flat_axis(n.half);
  double u = p[(k + 1) % 3], v = p[(k + 2) % 3];
  const double* q = n.params.data();
  Vec3 s{q[0] + u * q[3] + v * q[6], q[1] + u * q[4] + v * q[7], q[2] + u * q[5] + v * q[8]};
  double len = length(s);
  return len > 0 ? s / len : n.normal;
}

}  // namespace

TerminalSurface terminal_surface(const Node& n, const Ray& r, const TerminalHit& hit,
                                 uint64_t path) {
  switch (n.terminal) {
    case TerminalKind::Box:
      return {n.normal, box_normal(n), 0, path};
    case TerminalKind::NormalPlane:
      return {normal_plane_at(n, r.at(hit.t)), box_normal(n), 0, path};
    case TerminalKind::VoxelCells: {
      Vec3 g = voxel_block_normal(n, hit.part, r.at(hit.t));
      return {g, g, voxel_cell_diagonal(n, hit.part) / length(r.d), extend_path(path, hit.part)};
    }
    case TerminalKind::FogBrick:
      break;
  }
  return {n.normal, n.normal, 0, path};
}

Vec3 box_normal(const Node& n) {
  int k = flat_axis(n.half);
  if (k < 0) return n.normal;
  Vec3 g;
  g[k] = n.normal[k] < 0 ? -1.0 : 1.0;
  return g;
}

}  // namespace boxwood

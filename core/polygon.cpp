#include "core/polygon.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <span>
#include <stdexcept>
#include <vector>

namespace boxwood {

Node polygon_node(std::span<const Vec3> pts, uint32_t material, Affine* def_to_node,
                  double* area_out, double widen) {
  size_t n = pts.size();
  if (n < 3) throw std::invalid_argument("a polygon needs at least 3 points");
  for (Vec3 p : pts)
    if (!is_finite(p)) throw std::invalid_argument("a polygon point is not finite");
  // Newell's normal: robust for any planar polygon.
  Vec3 nn{0, 0, 0}, centroid{0, 0, 0};
  for (size_t i = 0; i < n; ++i) {
    Vec3 a = pts[i], b = pts[(i + 1) % n];
    nn += Vec3{(a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y)};
    centroid += a;
  }
  centroid = centroid / static_cast<double>(n);
  double area = length(nn) / 2;
  double extent = 0;
  for (Vec3 p : pts) extent = std::max(extent, length(p - centroid));
  if (!(area > 1e-14 * extent * extent) || extent == 0)
    throw std::invalid_argument("a polygon has zero area");
  Vec3 z = nn / (2 * area);
  // u along the longest edge, so a rectangle's box is the rectangle itself.
  size_t best = 0;
  for (size_t i = 1; i < n; ++i)
    if (length(pts[(i + 1) % n] - pts[i]) > length(pts[(best + 1) % n] - pts[best])) best = i;
  Vec3 u = normalize(pts[(best + 1) % n] - pts[best]);
  u = normalize(u - z * dot(u, z));
  Vec3 v = cross(z, u);
  // Polygon coordinates in (u, v), checked for planarity.
  // On the stack for the usual few corners: a mesh import makes one per face.
  std::array<std::array<double, 2>, 16> few;
  std::vector<std::array<double, 2>> many(n > few.size() ? n : 0);
  std::span<std::array<double, 2>> q = n > few.size() ? std::span(many) : std::span(few.data(), n);
  double lo_u = kInfinity, hi_u = -kInfinity, lo_v = kInfinity, hi_v = -kInfinity;
  for (size_t i = 0; i < n; ++i) {
    Vec3 d = pts[i] - centroid;
    if (std::fabs(dot(d, z)) > 1e-9 * extent)
      throw std::invalid_argument("a polygon is not planar");
    q[i] = {dot(d, u), dot(d, v)};
    lo_u = std::min(lo_u, q[i][0]);
    hi_u = std::max(hi_u, q[i][0]);
    lo_v = std::min(lo_v, q[i][1]);
    hi_v = std::max(hi_v, q[i][1]);
  }
  double cu = (lo_u + hi_u) / 2, cv = (lo_v + hi_v) / 2;
  Node node;
  node.half = {(hi_u - lo_u) / 2, (hi_v - lo_v) / 2, 0};
  node.normal = {0, 0, 1};
  node.material = material;
  // Each edge whose line is not a side of the bounding rectangle becomes a bound
  // (figure 7). Counter-clockwise order: inside is to the left of each edge.
  for (size_t i = 0; i < n; ++i) {
    double au = q[i][0] - cu, av = q[i][1] - cv;
    double bu = q[(i + 1) % n][0] - cu, bv = q[(i + 1) % n][1] - cv;
    double eu = bu - au, ev = bv - av;
    double len = std::hypot(eu, ev);
    if (len == 0) throw std::invalid_argument("a polygon repeats a point");
    // Left of edge: -ev·(x-a) + eu·(y-a) ≥ 0  ⇔  ev·x − eu·y ≤ ev·au − eu·av.
    HalfPlane hp{ev / len, -eu / len, (ev * au - eu * av) / len};
    for (size_t j = 0; j < n; ++j) {
      double s = hp.a * (q[j][0] - cu) + hp.b * (q[j][1] - cv) - hp.c;
      if (s > 1e-9 * extent) throw std::invalid_argument("a polygon is not convex");
    }
    bool on_rect_side = eu == 0 || ev == 0;  // a convex polygon's side lies on its box
    if (!on_rect_side) node.bounds.push_back({hp.a, hp.b, hp.c + widen});
  }
  node.half.x += widen;
  node.half.y += widen;
  // Node frame: origin at the rectangle's centre, axes u, v, z.
  Vec3 origin = centroid + u * cu + v * cv;
  Affine node_to_def = Affine::from_basis(u, v, z, origin);
  node.kind = NodeKind::Terminal;
  *def_to_node = *node_to_def.inverse();
  *area_out = area;
  return node;
}

}  // namespace boxwood

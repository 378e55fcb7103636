#include "core/bezier.h"

#include <algorithm>
#include <cmath>

namespace boxwood {

namespace {

void bernstein(double t, double w[4]) {
  double s = 1 - t;
  w[0] = s * s * s;
  w[1] = 3 * t * s * s;
  w[2] = 3 * t * t * s;
  w[3] = t * t * t;
}

void bernstein_derivative(double t, double w[4]) {
  double s = 1 - t;
  w[0] = -3 * s * s;
  w[1] = 3 * s * s - 6 * t * s;
  w[2] = 6 * t * s - 3 * t * t;
  w[3] = 3 * t * t;
}

Vec3 combine(const BezierPatch& b, const double wu[4], const double wv[4]) {
  Vec3 s{0, 0, 0};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) s += b.at(i, j) * (wu[i] * wv[j]);
  return s;
}

// combine() of each pair of weights (u weights, v weights) in one pass over
// the net: each sum adds the same products in the same order, so the same
// bits as a combine() each, with one load of every point.
template <size_t N>
std::array<Vec3, N> combine_all(const BezierPatch& b, const std::array<const double*, N>& wu,
                                const std::array<const double*, N>& wv) {
  std::array<Vec3, N> s{};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      Vec3 p = b.at(i, j);
      for (size_t k = 0; k < N; ++k) s[k] += p * (wu[k][i] * wv[k][j]);
    }
  return s;
}

// An upper bound of length(a), and one of its rounding: |x| + |y| + |z|
// is at least the length, and the factor covers the rounding of both.
double length_bound(Vec3 a) {
  return (std::fabs(a.x) + std::fabs(a.y) + std::fabs(a.z)) * (1 + 1e-9);
}

// One de Casteljau step at ½ on four points: the left and right halves.
void halve(const Vec3 c[4], Vec3 left[4], Vec3 right[4]) {
  Vec3 ab = (c[0] + c[1]) * 0.5, bc = (c[1] + c[2]) * 0.5, cd = (c[2] + c[3]) * 0.5;
  Vec3 abc = (ab + bc) * 0.5, bcd = (bc + cd) * 0.5, mid = (abc + bcd) * 0.5;
  left[0] = c[0], left[1] = ab, left[2] = abc, left[3] = mid;
  right[0] = mid, right[1] = bcd, right[2] = cd, right[3] = c[3];
}

// Splits along u (i) when `along_u`, else along v (j).
std::array<BezierPatch, 2> split2(const BezierPatch& b, bool along_u) {
  std::array<BezierPatch, 2> out;
  for (int k = 0; k < 4; ++k) {
    Vec3 c[4], l[4], r[4];
    for (int m = 0; m < 4; ++m) c[m] = along_u ? b.at(m, k) : b.at(k, m);
    halve(c, l, r);
    for (int m = 0; m < 4; ++m) {
      size_t idx = static_cast<size_t>(along_u ? 4 * m + k : 4 * k + m);
      out[0].p[idx] = l[m];
      out[1].p[idx] = r[m];
    }
  }
  return out;
}

}  // namespace

Vec3 evaluate(const BezierPatch& b, double u, double v) {
  double wu[4], wv[4];
  bernstein(u, wu);
  bernstein(v, wv);
  return combine(b, wu, wv);
}

SurfacePoint evaluate_derivatives(const BezierPatch& b, double u, double v) {
  double wu[4], wv[4], du[4], dv[4];
  bernstein(u, wu);
  bernstein(v, wv);
  bernstein_derivative(u, du);
  bernstein_derivative(v, dv);
  std::array<Vec3, 3> s = combine_all<3>(b, {wu, du, wu}, {wv, wv, dv});
  return {s[0], s[1], s[2]};
}

Vec3 patch_normal(const BezierPatch& b, double u, double v) {
  // Step inwards from a collapsed edge until the tangents span a plane.
  for (double step : {0.0, 1e-4, 1e-3, 1e-2}) {
    double uu = u + (u < 0.5 ? step : -step), vv = v + (v < 0.5 ? step : -step);
    double wu[4], wv[4], du[4], dv[4];
    bernstein(uu, wu);
    bernstein(vv, wv);
    bernstein_derivative(uu, du);
    bernstein_derivative(vv, dv);
    std::array<Vec3, 2> t = combine_all<2>(b, {du, wu}, {wv, dv});
    Vec3 n = cross(t[0], t[1]);
    Vec3 d0 = b.at(3, 3) - b.at(0, 0), d1 = b.at(3, 0) - b.at(0, 3);
    double len = length(n);
    // Most normals are far from the threshold: decided by a bound of the
    // scale, without its two square roots, the same way as by the scale.
    double bound = length_bound(d0) + length_bound(d1);
    if (len > 1e-12 * bound * bound) return normalize(n);
    double scale = length(d0) + length(d1);
    if (len > 1e-12 * scale * scale) return normalize(n);
  }
  return {0, 0, 1};
}

std::array<BezierPatch, 4> split4(const BezierPatch& b) {
  auto u = split2(b, true);
  auto lo = split2(u[0], false), hi = split2(u[1], false);
  return {lo[0], lo[1], hi[0], hi[1]};
}

BezierPatch quarter(const BezierPatch& b, int q) {
  return split2(split2(b, true)[static_cast<size_t>(q / 2)], false)[static_cast<size_t>(q % 2)];
}

OrientedBox fit_box(const BezierPatch& b) {
  // Axes from the control net's average directions: robust where a tangent
  // at the centre vanishes.
  Vec3 du = (b.at(3, 0) - b.at(0, 0)) + (b.at(3, 3) - b.at(0, 3));
  Vec3 dv = (b.at(0, 3) - b.at(0, 0)) + (b.at(3, 3) - b.at(3, 0));
  Vec3 z = cross(du, dv);
  Vec3 x = du;
  if (length(z) <= 1e-12 * (dot(du, du) + dot(dv, dv))) {
    z = patch_normal(b, 0.5, 0.5);
    x = std::fabs(z.x) < 0.9 ? cross(z, Vec3{1, 0, 0}) : cross(z, Vec3{0, 1, 0});
  }
  z = normalize(z);
  x = normalize(x - z * dot(x, z));
  Vec3 y = cross(z, x);
  Vec3 lo{kInfinity, kInfinity, kInfinity}, hi = -lo;
  for (const Vec3& p : b.p) {
    Vec3 q{dot(p, x), dot(p, y), dot(p, z)};
    lo = vmin(lo, q);
    hi = vmax(hi, q);
  }
  Vec3 c = (lo + hi) * 0.5;
  Vec3 origin = x * c.x + y * c.y + z * c.z;
  OrientedBox box;
  box.to_frame = *Affine::from_basis(x, y, z, origin).inverse();
  box.half = (hi - lo) * 0.5;
  return box;
}

double bilinear_deviation(const BezierPatch& b) {
  Vec3 c00 = b.at(0, 0), c10 = b.at(3, 0), c01 = b.at(0, 3), c11 = b.at(3, 3);
  double d2 = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      Vec3 e = b.at(i, j) - bilinear(c00, c10, c01, c11, i / 3.0, j / 3.0);
      d2 = std::max(d2, dot(e, e));
    }
  return std::sqrt(d2);
}

BezierPatch transformed(const BezierPatch& b, const Affine& a) {
  BezierPatch out;
  for (size_t k = 0; k < 16; ++k) out.p[k] = a.point(b.p[k]);
  return out;
}

}  // namespace boxwood

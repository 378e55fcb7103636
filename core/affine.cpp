#include "core/affine.h"

#include <cmath>
#include <numbers>

namespace boxwood {

Affine Affine::translate(Vec3 t) {
  Affine a;
  a.m[0][3] = t.x;
  a.m[1][3] = t.y;
  a.m[2][3] = t.z;
  return a;
}

Affine Affine::scale(Vec3 s) {
  Affine a;
  a.m[0][0] = s.x;
  a.m[1][1] = s.y;
  a.m[2][2] = s.z;
  return a;
}

Affine Affine::rotate(Vec3 axis, double degrees) {
  Vec3 k = normalize(axis);
  double th = degrees * std::numbers::pi / 180.0;
  double c = std::cos(th), s = std::sin(th), v = 1 - c;
  // Exact quarter turns keep axis-aligned scenes exactly axis-aligned.
  double q = std::remainder(degrees, 90.0);
  if (q == 0.0) {
    int turns = static_cast<int>(std::lround(degrees / 90.0)) & 3;
    const double cs[4] = {1, 0, -1, 0}, sn[4] = {0, 1, 0, -1};
    c = cs[turns];
    s = sn[turns];
    v = 1 - c;
  }
  Affine a;
  a.m[0] = {k.x * k.x * v + c, k.x * k.y * v - k.z * s, k.x * k.z * v + k.y * s, 0};
  a.m[1] = {k.y * k.x * v + k.z * s, k.y * k.y * v + c, k.y * k.z * v - k.x * s, 0};
  a.m[2] = {k.z * k.x * v - k.y * s, k.z * k.y * v + k.x * s, k.z * k.z * v + c, 0};
  return a;
}

Affine Affine::from_basis(Vec3 x, Vec3 y, Vec3 z, Vec3 origin) {
  Affine a;
  for (int r = 0; r < 3; ++r) a.m[r] = {x[r], y[r], z[r], origin[r]};
  return a;
}

double Affine::determinant() const {
  return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
         m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
         m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

bool Affine::is_finite() const {
  for (const auto& row : m)
    for (double v : row)
      if (!std::isfinite(v)) return false;
  return true;
}

std::optional<Affine> Affine::inverse() const {
  double det = determinant();
  if (!std::isfinite(det) || det == 0.0) return std::nullopt;
  double id = 1.0 / det;
  Affine r;
  r.m[0][0] = (m[1][1] * m[2][2] - m[1][2] * m[2][1]) * id;
  r.m[0][1] = (m[0][2] * m[2][1] - m[0][1] * m[2][2]) * id;
  r.m[0][2] = (m[0][1] * m[1][2] - m[0][2] * m[1][1]) * id;
  r.m[1][0] = (m[1][2] * m[2][0] - m[1][0] * m[2][2]) * id;
  r.m[1][1] = (m[0][0] * m[2][2] - m[0][2] * m[2][0]) * id;
  r.m[1][2] = (m[0][2] * m[1][0] - m[0][0] * m[1][2]) * id;
  r.m[2][0] = (m[1][0] * m[2][1] - m[1][1] * m[2][0]) * id;
  r.m[2][1] = (m[0][1] * m[2][0] - m[0][0] * m[2][1]) * id;
  r.m[2][2] = (m[0][0] * m[1][1] - m[0][1] * m[1][0]) * id;
  Vec3 t = r.vector(translation());
  r.m[0][3] = -t.x;
  r.m[1][3] = -t.y;
  r.m[2][3] = -t.z;
  if (!r.is_finite()) return std::nullopt;
  return r;
}

Affine compose(const Affine& a, const Affine& b) {
  Affine r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 4; ++j) {
      double s = a.m[i][0] * b.m[0][j] + a.m[i][1] * b.m[1][j] + a.m[i][2] * b.m[2][j];
      if (j == 3) s += a.m[i][3];
      r.m[i][j] = s;
    }
  }
  return r;
}

}  // namespace boxwood

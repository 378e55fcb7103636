// Affine maps in long double, for compositions whose result is much smaller
// than their steps: a part placed 1 km from the origin inside a group centred
// beside it. In double each step would round at the kilometre's scale, and
// neighbours placed by separate edges would no longer meet exactly; composed
// here and rounded once, an edge is as exact as its own entries.
#pragma once
#include <cmath>
#include <optional>

#include "core/affine.h"

namespace boxwood {

struct AffineLong {
  long double m[3][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}};

  explicit AffineLong(const Affine& a) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) m[r][c] = a.m[r][c];
  }
  AffineLong() = default;

  // Rounded to double once.
  Affine narrow() const {
    Affine a;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) a.m[r][c] = static_cast<double>(m[r][c]);
    return a;
  }
};

// (a ∘ b)(p) = a(b(p)).
inline AffineLong compose(const AffineLong& a, const AffineLong& b) {
  AffineLong r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 4; ++j) {
      long double s = j == 3 ? a.m[i][3] : 0;
      for (int k = 0; k < 3; ++k) s += a.m[i][k] * b.m[k][j];
      r.m[i][j] = s;
    }
  return r;
}

// None when the linear part is singular or not finite.
inline std::optional<AffineLong> inverse(const AffineLong& a) {
  const auto& m = a.m;
  long double c00 = m[1][1] * m[2][2] - m[1][2] * m[2][1];
  long double c01 = m[1][2] * m[2][0] - m[1][0] * m[2][2];
  long double c02 = m[1][0] * m[2][1] - m[1][1] * m[2][0];
  long double det = m[0][0] * c00 + m[0][1] * c01 + m[0][2] * c02;
  if (!std::isfinite(det) || det == 0) return std::nullopt;
  long double id = 1 / det;
  AffineLong r;
  r.m[0][0] = c00 * id;
  r.m[0][1] = (m[0][2] * m[2][1] - m[0][1] * m[2][2]) * id;
  r.m[0][2] = (m[0][1] * m[1][2] - m[0][2] * m[1][1]) * id;
  r.m[1][0] = c01 * id;
  r.m[1][1] = (m[0][0] * m[2][2] - m[0][2] * m[2][0]) * id;
  r.m[1][2] = (m[0][2] * m[1][0] - m[0][0] * m[1][2]) * id;
  r.m[2][0] = c02 * id;
  r.m[2][1] = (m[0][1] * m[2][0] - m[0][0] * m[2][1]) * id;
  r.m[2][2] = (m[0][0] * m[1][1] - m[0][1] * m[1][0]) * id;
  for (int i = 0; i < 3; ++i)
    r.m[i][3] = -(r.m[i][0] * m[0][3] + r.m[i][1] * m[1][3] + r.m[i][2] * m[2][3]);
  return r;
}

}  // namespace boxwood

// A 3x4 affine map: p' = L p + t. Edges carry one from the parent's frame into
// the child's frame; a ray keeps its parameter t under it (no renormalising).
#pragma once
#include <array>
#include <optional>

#include "core/vec.h"

namespace boxwood {

struct Affine {
  // Row-major: m[r][0..2] is the linear part, m[r][3] the translation.
  std::array<std::array<double, 4>, 3> m{{{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}}};

  static Affine identity() { return {}; }
  static Affine translate(Vec3 t);
  static Affine scale(Vec3 s);
  // Rotation by `degrees` about `axis` (right-handed).
  static Affine rotate(Vec3 axis, double degrees);
  // Columns are the images of the x, y, z axes; `origin` the image of 0.
  static Affine from_basis(Vec3 x, Vec3 y, Vec3 z, Vec3 origin);

  Vec3 point(Vec3 p) const {
    return {m[0][0] * p.x + m[0][1] * p.y + m[0][2] * p.z + m[0][3],
            m[1][0] * p.x + m[1][1] * p.y + m[1][2] * p.z + m[1][3],
            m[2][0] * p.x + m[2][1] * p.y + m[2][2] * p.z + m[2][3]};
  }
  Vec3 vector(Vec3 v) const {
    return {m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z,
            m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
            m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
  }
  // Lᵀ v: carries a normal from this map's destination frame back to its source.
  Vec3 transpose_vector(Vec3 v) const {
    return {m[0][0] * v.x + m[1][0] * v.y + m[2][0] * v.z,
            m[0][1] * v.x + m[1][1] * v.y + m[2][1] * v.z,
            m[0][2] * v.x + m[1][2] * v.y + m[2][2] * v.z};
  }
  Vec3 translation() const { return {m[0][3], m[1][3], m[2][3]}; }
  Vec3 column(int c) const { return {m[0][c], m[1][c], m[2][c]}; }
  double determinant() const;
  bool is_finite() const;
  // None when the linear part is singular (or not finite).
  std::optional<Affine> inverse() const;
};

// (a ∘ b)(p) = a(b(p)): apply b first.
Affine compose(const Affine& a, const Affine& b);

}  // namespace boxwood

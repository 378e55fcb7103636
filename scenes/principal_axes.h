// Principal axes of a point set: the eigenvectors of its covariance, the
// frame in which a box around the points is (nearly) smallest. Used to orient
// hierarchy boxes and to put repeated pieces in a canonical pose.
#pragma once
#include <array>
#include <span>

#include "core/vec.h"

namespace boxwood {

struct Axes {
  std::array<Vec3, 3> axis;      // orthonormal, right-handed (axis[2] = axis[0] × axis[1])
  std::array<double, 3> spread;  // variance along each axis, largest first
};

// Mean and covariance, accumulated about the first point for accuracy.
class Moments {
 public:
  void add(Vec3 p);
  size_t count() const { return n_; }
  Vec3 mean() const;
  Axes axes() const;

 private:
  size_t n_ = 0;
  Vec3 ref_, sum_;
  double xx_ = 0, yy_ = 0, zz_ = 0, xy_ = 0, yz_ = 0, zx_ = 0;
};

// Eigen-decomposition of a symmetric 3×3 matrix (cyclic Jacobi).
Axes symmetric_eigen(const std::array<std::array<double, 3>, 3>& m);

}  // namespace boxwood

// A ray o + t·d. Under an affine map both o and d are mapped and t is kept:
// the direction is never renormalised in a local frame, so hit distances found
// in different frames compare directly.
#pragma once
#include <limits>

#include "core/affine.h"

namespace boxwood {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

struct Ray {
  Vec3 o, d;
  Vec3 at(double t) const { return o + d * t; }
};

inline Ray transform(const Affine& a, const Ray& r) {
  return {a.point(r.o), a.vector(r.d)};
}

// pbrt's γ(n) = n·u / (1 − n·u): a bound on the relative error of n roundings.
constexpr double gamma(int n) {
  constexpr double u = std::numeric_limits<double>::epsilon() * 0.5;
  return (n * u) / (1 - n * u);
}

}  // namespace boxwood

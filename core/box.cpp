#include "core/box.h"

#include <cmath>

namespace boxwood {

bool inside_bounds(std::span<const HalfPlane> bounds, double u, double v, double eu, double ev) {
  for (const HalfPlane& hp : bounds) {
    double au = hp.a * u, bv = hp.b * v;
    double slack = (std::fabs(au) + std::fabs(bv) + std::fabs(hp.c)) * gamma(4) +
                   std::fabs(hp.a) * eu + std::fabs(hp.b) * ev;
    if (au + bv > hp.c + slack) return false;
  }
  return true;
}

}  // namespace boxwood

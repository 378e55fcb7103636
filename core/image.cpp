#include "core/image.h"

#include <cmath>
#include <stdexcept>

namespace boxwood {

double rmse(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height) throw std::invalid_argument("size mismatch");
  double s = 0;
  for (size_t i = 0; i < a.rgb.size(); ++i) {
    double d = static_cast<double>(a.rgb[i]) - b.rgb[i];
    s += d * d;
  }
  return a.rgb.empty() ? 0 : std::sqrt(s / static_cast<double>(a.rgb.size()));
}

}  // namespace boxwood

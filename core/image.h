// A linear-light RGB float image, row-major, row 0 at the top.
#pragma once
#include <vector>

#include "core/vec.h"

namespace boxwood {

struct Image {
  int width = 0, height = 0;
  std::vector<float> rgb;  // 3 floats per pixel

  Image() = default;
  Image(int w, int h) : width(w), height(h), rgb(static_cast<size_t>(w) * h * 3, 0.f) {}
  void set(int x, int y, Color c) {
    float* p = &rgb[(static_cast<size_t>(y) * width + x) * 3];
    p[0] = static_cast<float>(c.x);
    p[1] = static_cast<float>(c.y);
    p[2] = static_cast<float>(c.z);
  }
  Color get(int x, int y) const {
    const float* p = &rgb[(static_cast<size_t>(y) * width + x) * 3];
    return {p[0], p[1], p[2]};
  }
};

// Root-mean-square difference over all channels; the images must match in size.
double rmse(const Image& a, const Image& b);

}  // namespace boxwood

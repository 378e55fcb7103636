// The pinhole camera (docs/CLI.md, "The camera"), in double precision. The image may be a
// window of a larger virtual image (a tile of a deep-zoom pyramid): pixel (i, j)
// of the window is pixel (offset_x + i, offset_y + j) of the full image.
#pragma once
#include <cstdint>

#include "core/ray.h"
#include "core/scene.h"

namespace boxwood {

struct Camera {
  Vec3 eye, f, r, u;
  double s = 1;                   // tan(fov / 2)
  double full_w = 1, full_h = 1;  // the full image, in pixels

  // Throws std::invalid_argument for a degenerate view (eye at look, up along
  // the view direction, fov outside (0, 180), non-finite numbers).
  static Camera from_view(const View& v, double full_w, double full_h);

  // The primary ray through the point (x, y) of the full image, in pixels
  // (the centre of pixel (i, j) is (i + ½, j + ½)); its direction is unit length.
  Ray ray(double x, double y) const;
  // The angle, in radians per unit length along a unit ray, one pixel subtends
  // near the centre; what resolution clipping measures against.
  double pixel_spread() const { return 2 * s / full_w; }
};

}  // namespace boxwood

#include "core/camera.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace boxwood {

Camera Camera::from_view(const View& v, double full_w, double full_h) {
  if (!is_finite(v.eye) || !is_finite(v.look) || !is_finite(v.up) || !std::isfinite(v.fov))
    throw std::invalid_argument("view '" + v.name + "' has a non-finite number");
  if (!(v.fov > 0 && v.fov < 180))
    throw std::invalid_argument("fov must be in (0, 180) degrees, got " + std::to_string(v.fov));
  if (!(full_w >= 1 && full_h >= 1)) throw std::invalid_argument("image size must be positive");
  Camera c;
  c.eye = v.eye;
  Vec3 fwd = v.look - v.eye;
  if (length(fwd) == 0) throw std::invalid_argument("view '" + v.name + "': eye equals look");
  c.f = normalize(fwd);
  Vec3 right = cross(c.f, v.up);
  if (length(right) <= 1e-12 * length(v.up))
    throw std::invalid_argument("view '" + v.name + "': up is parallel to the view direction");
  c.r = normalize(right);
  c.u = cross(c.r, c.f);
  c.s = std::tan(v.fov * std::numbers::pi / 360.0);
  c.full_w = full_w;
  c.full_h = full_h;
  return c;
}

Ray Camera::ray(double x, double y) const {
  double a = s * (2 * x / full_w - 1);
  double b = s * (full_h / full_w) * (1 - 2 * y / full_h);
  return {eye, normalize(f + r * a + u * b)};
}

}  // namespace boxwood

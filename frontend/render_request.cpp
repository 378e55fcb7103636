#include "frontend/render_request.h"

#include <stdexcept>

namespace boxwood {

const View* find_view(const Scene& scene, const std::string& name) {
  for (const View& v : scene.views)
    if (v.name == name) return &v;
  return nullptr;
}

std::string no_such_view(const Scene& scene, const std::string& name) {
  std::string names;
  for (const View& v : scene.views) names += (names.empty() ? "" : ", ") + v.name;
  return scene.name + " has no view '" + name + "' (have: " + names + ")";
}

View resolve_view(const Scene& scene, const ViewChoice& c) {
  const View* base = nullptr;
  if (c.name.empty()) {
    if (!scene.views.empty()) base = &scene.views.front();
  } else {
    base = find_view(scene, c.name);
    if (!base) throw std::invalid_argument(no_such_view(scene, c.name));
  }
  if (!base && !(c.eye && c.look))
    throw std::invalid_argument("the scene has no views: give eye and look");
  View v = base ? *base : View{};
  if (c.custom()) v.name = c.name.empty() ? "custom" : c.name + "+custom";
  if (c.eye) v.eye = *c.eye;
  if (c.look) v.look = *c.look;
  if (c.up) v.up = *c.up;
  if (c.fov) {
    if (!(*c.fov > 0 && *c.fov < 180))
      throw std::invalid_argument("fov must be in (0, 180) degrees");
    v.fov = *c.fov;
  }
  return v;
}

RenderSettings render_settings(const ImageRequest& r) {
  const ImageWindow& w = r.window;
  bool windowed = w.full_w != 0 || w.full_h != 0 || w.x0 != 0 || w.y0 != 0;
  if (windowed) {
    if (w.full_w < 1 || w.full_h < 1 || w.full_w > kMaxFullSide || w.full_h > kMaxFullSide)
      throw std::invalid_argument("the full image must be from 1 to 2^53 pixels a side");
    if (w.x0 < 0 || w.y0 < 0 || w.x0 > w.full_w - r.width || w.y0 > w.full_h - r.height)
      throw std::invalid_argument("the window must lie inside the full image");
  }
  RenderSettings s;
  s.width = r.width;
  s.height = r.height;
  if (windowed) {
    s.full_width = static_cast<double>(w.full_w);
    s.full_height = static_cast<double>(w.full_h);
    s.offset_x = static_cast<double>(w.x0);
    s.offset_y = static_cast<double>(w.y0);
  }
  s.spp = r.spp;
  s.lod_px = r.lod_px;
  s.tol_px = r.tol_px;
  s.threads = r.threads;
  return s;
}

}  // namespace boxwood

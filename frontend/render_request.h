// What `boxwood render` and `boxwood serve` both turn into a View and
// RenderSettings, so the command line and the tile service build them the
// same way (and a tile can be reproduced exactly from the command line).
#pragma once
#include <cstdint>
#include <optional>
#include <string>

#include "core/render.h"

namespace boxwood {

// A named view of the scene (empty: its first), or one given by its numbers,
// or a named one with some numbers replaced.
struct ViewChoice {
  std::string name;
  std::optional<Vec3> eye, look, up;
  std::optional<double> fov;
  bool custom() const { return eye || look || up || fov; }
};

// The image is the window [x0, x0 + width) × [y0, y0 + height) of a full
// virtual image full_w × full_h (0: the image is the whole view).
struct ImageWindow {
  int64_t full_w = 0, full_h = 0;
  int64_t x0 = 0, y0 = 0;
};

struct ImageRequest {
  int width = 640, height = 480;
  ImageWindow window;
  int spp = 1;
  double lod_px = 0;
  double tol_px = 0.5;  // subdivision tolerance of expanded surfaces
  int threads = 0;
};

// Full images up to 2^53 pixels a side keep every pixel coordinate exact.
constexpr int64_t kMaxFullSide = int64_t{1} << 53;

// The scene's view named `name`, or null.
const View* find_view(const Scene& scene, const std::string& name);
// The message for a view the scene does not have, listing those it has.
std::string no_such_view(const Scene& scene, const std::string& name);

// Throws std::invalid_argument: an unknown view name (listing the scene's), a
// fov outside (0, 180), a scene without views and no eye/look given.
View resolve_view(const Scene& scene, const ViewChoice& choice);

// Throws std::invalid_argument for a window outside its full image.
RenderSettings render_settings(const ImageRequest& request);

}  // namespace boxwood

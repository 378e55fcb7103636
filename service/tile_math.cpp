#include "service/tile_math.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "core/camera.h"

namespace boxwood {

int64_t tiles_per_side(int z) {
  if (z < 0 || z > 44) throw std::invalid_argument("zoom must be from 0 to 44");
  return int64_t{1} << z;
}

ImageRequest tile_request(const TileIndex& t, int spp, double lod_px) {
  int64_t n = tiles_per_side(t.z);
  if (t.x < 0 || t.y < 0 || t.x >= n || t.y >= n)
    throw std::invalid_argument("tile x and y must be from 0 to 2^z - 1");
  ImageRequest r;
  r.width = r.height = kTilePixels;
  r.window = {n * kTilePixels, n * kTilePixels, t.x * kTilePixels, t.y * kTilePixels};
  r.spp = spp;
  r.lod_px = lod_px;
  return r;
}

namespace {

// The eight corners of the root box, in the world frame; false when the root
// map cannot be inverted (then nothing is decided).
bool root_corners(const Scene& scene, std::array<Vec3, 8>* out) {
  std::optional<Affine> to_world = scene.root.to_child.inverse();
  if (!to_world) return false;
  Vec3 h = scene.root.child_half;
  for (int i = 0; i < 8; ++i)
    (*out)[i] = to_world->point({i & 1 ? h.x : -h.x, i & 2 ? h.y : -h.y, i & 4 ? h.z : -h.z});
  return true;
}

}  // namespace

bool window_misses_scene(const Scene& scene, const View& view, const ImageRequest& r) {
  std::array<Vec3, 8> corners;
  if (!root_corners(scene, &corners)) return false;
  RenderSettings s = render_settings(r);
  double fw = s.full_width > 0 ? s.full_width : s.width;
  double fh = s.full_height > 0 ? s.full_height : s.height;
  Camera cam = Camera::from_view(view, fw, fh);
  // The window's rays d = f + r·a + u·b (camera.h) have a in [a0, a1] and b in
  // [b1, b0]: a pyramid with apex at the eye, bounded by four planes, each
  // spanned by one edge's direction and r or u (no cancellation at deep zoom).
  double a0 = cam.s * (2 * s.offset_x / fw - 1), a1 = cam.s * (2 * (s.offset_x + s.width) / fw - 1);
  double k = cam.s * (fh / fw);
  double b0 = k * (1 - 2 * s.offset_y / fh), b1 = k * (1 - 2 * (s.offset_y + s.height) / fh);
  Vec3 centre = cam.f + cam.r * ((a0 + a1) / 2) + cam.u * ((b0 + b1) / 2);
  Vec3 planes[4] = {cross(cam.f + cam.r * a0, cam.u), cross(cam.f + cam.r * a1, cam.u),
                    cross(cam.f + cam.u * b0, cam.r), cross(cam.f + cam.u * b1, cam.r)};
  double scale = 0;
  for (const Vec3& c : corners) scale = std::max(scale, length(c - cam.eye));
  // Far above the rounding of the rays and of the slab test (a few ulps of the
  // distance), far below the scene: only boxes clearly outside count.
  double margin = 1e-9 * scale;
  for (Vec3 n : planes) {
    n = normalize(n);
    if (dot(n, centre) < 0) n = -n;
    bool all_outside = true;
    for (const Vec3& c : corners) all_outside = all_outside && dot(n, c - cam.eye) < -margin;
    if (all_outside) return true;
  }
  return false;
}

Image background_image(const Scene& scene, const ImageRequest& r) {
  Color sum{0, 0, 0};
  for (int k = 0; k < r.spp; ++k) sum += scene.background;
  Color c = sum / r.spp;
  Image img(r.width, r.height);
  for (int y = 0; y < r.height; ++y)
    for (int x = 0; x < r.width; ++x) img.set(x, y, c);
  return img;
}

}  // namespace boxwood

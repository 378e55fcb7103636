// The tile pyramid over a view's image plane: at zoom z the view is a square
// image of 256·2^z pixels, cut into 256×256 tiles, (0, 0) at the top left. A
// tile is the off-axis sub-frustum of that image, rendered as a window of it.
#pragma once
#include <cstdint>

#include "core/image.h"
#include "core/scene.h"
#include "frontend/render_request.h"

namespace boxwood {

constexpr int kTilePixels = 256;

struct TileIndex {
  int z = 0;
  int64_t x = 0, y = 0;
};

// Tiles a side at zoom z (z from 0 to 44, which keeps the image under 2^53).
int64_t tiles_per_side(int z);

// The render request of a tile (the full image, the window, 256×256).
ImageRequest tile_request(const TileIndex& t, int spp, double lod_px);

// True only when no primary ray of the window can reach the scene's root box,
// so the window renders to the background alone. Conservative: a window near
// the box's silhouette counts as not empty.
bool window_misses_scene(const Scene& scene, const View& view, const ImageRequest& request);

// What render() produces for a window whose rays all miss: the background,
// averaged over the samples exactly as render() averages them.
Image background_image(const Scene& scene, const ImageRequest& request);

}  // namespace boxwood

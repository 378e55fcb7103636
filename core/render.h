// An image of a view, rendered by tiles in parallel. Every pixel depends only
// on its own coordinates in the full image, so the result is bit-identical
// whatever the thread count, tile order, shard or cache budget.
#pragma once
#include <cstdint>
#include <functional>
#include <vector>

#include "core/access_trace.h"
#include "core/image.h"
#include "core/trace.h"

namespace boxwood {

// A shard of a render split over processes (`render --tiles I/N`): the tiles
// whose index in row-major order is `index` modulo `count`.
struct TileSubset {
  int index = 0, count = 1;
};

struct RenderSettings {
  int width = 640, height = 480;  // the image produced
  // The full image this one is a window of (0: the same as width/height), and
  // the window's top-left pixel in it: a tile of a deep-zoom pyramid.
  double full_width = 0, full_height = 0;
  double offset_x = 0, offset_y = 0;
  int spp = 1;          // samples per pixel
  double lod_px = 0;    // resolution clipping: 0 searches to the terminals
  double tol_px = 0.5;  // expanded surfaces stop subdividing under this many pixels
  int threads = 0;      // 0: all cores
  TileSubset tiles;     // which tiles to render (all, by default)
  // Work units of scattered pixels instead of 32x32 tiles: neighbours are far
  // apart in time, which defeats the working set's coherence (a benchmark of
  // it). The image is the same.
  bool scattered = false;
  // Called now and then from worker threads with (tiles done, tiles total).
  std::function<void(int, int)> progress;
  // Polled between tiles; returning true abandons the render (it then throws).
  std::function<bool()> cancelled;
  // When set, records the working set's accesses pixel by pixel
  // (core/access_trace.h); the same whatever the thread count.
  AccessTrace* trace = nullptr;
};

struct RenderResult {
  Image image;
  // Per pixel, row-major: the fraction of its primary rays that met a surface.
  std::vector<float> coverage;
  TraceCounters counters;
  double time_s = 0;
};

constexpr int kTileSize = 32;

// Throws std::invalid_argument for bad settings or view, std::runtime_error when
// the scene's nodes cannot be read.
RenderResult render(const Scene& scene, const View& view, const RenderSettings& settings);

// The sample positions inside a pixel, in [0,1)²: its centre for one sample,
// else a rotated R2 sequence keyed by the pixel's full-image coordinates.
void pixel_samples(int64_t px, int64_t py, int spp, double* xy);

}  // namespace boxwood

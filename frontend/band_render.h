// A render made and handed on a band of whole tile rows at a time, top to
// bottom: an image larger than memory (32768x32768 is 16 GB of pixels) is
// never held whole, only one band of it, while its writer (an image file, a
// shard file) takes each band as it is finished. Every pixel depends only on
// its coordinates in the full image (core/render.h), so the bands are, pixel
// for pixel, the image one render of the whole would make.
#pragma once
#include <cstdint>
#include <functional>

#include "core/render.h"

namespace boxwood {

// Rows per band of an image `width` wide when a band may hold `budget_bytes`
// (each pixel holds its colour and its coverage, 16 bytes): a multiple of the
// tile size, at least one tile row, at most `height`.
int band_rows(int width, int height, uint64_t budget_bytes);

// Renders `s` in bands of `rows` rows (the last one the rest) and hands each
// to `sink` with its first row, in order. `s.tiles` picks tiles of the whole
// image, as in one render; `s.progress` sees the tiles of the whole render.
// Returns the counters and time of the whole render (and no image).
RenderResult render_in_bands(const Scene& scene, const View& view, const RenderSettings& s,
                             int rows,
                             const std::function<void(const RenderResult& band, int y0)>& sink);

}  // namespace boxwood

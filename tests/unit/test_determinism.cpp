// The same inputs give bit-identical images whatever the thread count, the
// shard split or the window, with one sample per pixel or many.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "core/render.h"
#include "scenes/builtin.h"

namespace boxwood {
namespace {

constexpr int kW = 96, kH = 64;

const Scene& city() {
  static const Scene s = load_builtin("city");
  return s;
}

RenderResult render_city(RenderSettings rs) {
  rs.width = rs.width ? rs.width : kW;
  rs.height = rs.height ? rs.height : kH;
  return render(city(), city().views.front(), rs);
}

// TBB keeps to one worker per core unless told otherwise: let eight threads
// really run, interleaving their tiles, even on a small machine.
tbb::global_control allow_threads(int n) {
  return tbb::global_control(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(n));
}

RenderSettings with_threads(int threads, int spp = 1) {
  RenderSettings rs;
  rs.width = kW;
  rs.height = kH;
  rs.threads = threads;
  rs.spp = spp;
  return rs;
}

TEST(Determinism, SameImageAtOneTwoAndEightThreads) {
  auto allow = allow_threads(8);
  RenderResult one = render_city(with_threads(1));
  RenderResult two = render_city(with_threads(2));
  RenderResult eight = render_city(with_threads(8));
  EXPECT_EQ(one.image.rgb, two.image.rgb);
  EXPECT_EQ(one.image.rgb, eight.image.rgb);
  // The counters add up to the same totals too.
  EXPECT_EQ(one.counters.rays, eight.counters.rays);
  EXPECT_EQ(one.counters.box_tests, eight.counters.box_tests);
}

TEST(Determinism, ShardsCombineToTheFullImage) {
  RenderResult full = render_city(with_threads(2));
  const int shards = 3;
  const int tiles_x = (kW + kTileSize - 1) / kTileSize;
  Image combined(kW, kH);
  uint64_t primary = 0;
  for (int k = 0; k < shards; ++k) {
    RenderSettings rs = with_threads(2);
    rs.tiles = {k, shards};
    RenderResult part = render_city(rs);
    primary += part.counters.rays[0];
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        int tile = (y / kTileSize) * tiles_x + x / kTileSize;
        if (tile % shards == k) combined.set(x, y, part.image.get(x, y));
      }
  }
  EXPECT_EQ(combined.rgb, full.image.rgb);
  EXPECT_EQ(primary, full.counters.rays[0]);  // every pixel rendered exactly once
}

TEST(Determinism, WindowOfTheFullImageEqualsItsCrop) {
  RenderResult full = render_city(with_threads(2));
  RenderSettings rs = with_threads(2);
  rs.width = 40;
  rs.height = 30;
  rs.full_width = kW;
  rs.full_height = kH;
  rs.offset_x = 37;
  rs.offset_y = 21;
  RenderResult win = render_city(rs);
  for (int y = 0; y < rs.height; ++y)
    for (int x = 0; x < rs.width; ++x) {
      Color a = win.image.get(x, y), b = full.image.get(x + 37, y + 21);
      ASSERT_TRUE(a.x == b.x && a.y == b.y && a.z == b.z) << x << "," << y;
    }
}

TEST(Determinism, ManySamplesPerPixelAreDeterministic) {
  auto allow = allow_threads(8);
  RenderResult a = render_city(with_threads(1, 4));
  RenderResult b = render_city(with_threads(2, 4));
  RenderResult c = render_city(with_threads(8, 4));
  EXPECT_EQ(a.image.rgb, b.image.rgb);
  EXPECT_EQ(a.image.rgb, c.image.rgb);
  EXPECT_EQ(a.counters.rays[0], 4u * kW * kH);
  // And the samples are not all at the pixel centre.
  RenderResult centre = render_city(with_threads(2, 1));
  EXPECT_NE(a.image.rgb, centre.image.rgb);
}

TEST(Determinism, PixelSamplesDependOnlyOnThePixel) {
  std::vector<double> a(8), b(8);
  pixel_samples(1234567, 89, 4, a.data());
  pixel_samples(1234567, 89, 4, b.data());
  EXPECT_EQ(a, b);
  for (double v : a) {
    EXPECT_GE(v, 0);
    EXPECT_LT(v, 1);
  }
  pixel_samples(1234568, 89, 4, b.data());
  EXPECT_NE(a, b);
}

}  // namespace
}  // namespace boxwood

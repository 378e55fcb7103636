// The tile pyramid's maths, without HTTP: windows, deep-zoom precision, the
// empty-tile shortcut, ETags, the tile cache and the render gate.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "core/render.h"
#include "scenes/builtin.h"
#include "service/etag.h"
#include "service/render_gate.h"
#include "service/tile_cache.h"
#include "service/tile_math.h"
#include "tests/support.h"

namespace boxwood {
namespace {

TEST(TileMath, TileIsAWindowOfTheZoomLevelsSquareImage) {
  ImageRequest r = tile_request({3, 5, 2}, 1, 0);
  EXPECT_EQ(r.width, 256);
  EXPECT_EQ(r.height, 256);
  EXPECT_EQ(r.window.full_w, 2048);
  EXPECT_EQ(r.window.full_h, 2048);
  EXPECT_EQ(r.window.x0, 5 * 256);
  EXPECT_EQ(r.window.y0, 2 * 256);
  RenderSettings s = render_settings(r);
  EXPECT_EQ(s.full_width, 2048);
  EXPECT_EQ(s.offset_y, 512);
  ImageRequest deep = tile_request({30, (int64_t{1} << 30) - 1, 7}, 1, 0);
  EXPECT_EQ(deep.window.full_w, int64_t{256} << 30);
  EXPECT_EQ(deep.window.x0, ((int64_t{1} << 30) - 1) * 256);
  EXPECT_THROW(tile_request({3, 8, 0}, 1, 0), std::invalid_argument);
  EXPECT_THROW(tile_request({3, 0, -1}, 1, 0), std::invalid_argument);
  EXPECT_THROW(tile_request({45, 0, 0}, 1, 0), std::invalid_argument);
}

TEST(TileMath, WindowMustLieInsideTheFullImage) {
  ImageRequest r;
  r.width = r.height = 256;
  r.window = {512, 512, 257, 0};
  EXPECT_THROW(render_settings(r), std::invalid_argument);
  r.window = {512, 512, 256, 256};
  EXPECT_NO_THROW(render_settings(r));
  r.window = {0, 512, 0, 0};
  EXPECT_THROW(render_settings(r), std::invalid_argument);
}

// A large rectangle seen from above; one of its edges runs at 30 degrees across
// the image. At deep zoom the edge must still be a straight line, pixel-sharp:
// primary rays in single precision would snap it to a staircase of steps many
// pixels long at zoom 20 (a pixel there is 2^-28 of the view).
class DeepZoom : public ::testing::TestWithParam<int> {};

TEST_P(DeepZoom, EdgeStaysStraightAndSharp) {
  test::SceneKit kit;
  Part rect = kit.builder.rect(2000, 2000, 0);
  Affine place = compose(Affine::rotate({0, 0, 1}, 30), Affine::translate({1000, 0, 0}));
  Scene scene = kit.scene(rect, place);
  scene.ambient = {1, 1, 1};
  View view{"top", {0, 0, 1000}, {0, 0, 0}, {0, 1, 0}, 60};
  const int z = GetParam();
  const double n = 256.0 * std::ldexp(1.0, z);
  // Where the edge x' = 0 of the placed rectangle (through the origin, at 30
  // degrees) crosses the image: its point at distance 0.1 from the centre.
  Camera cam = Camera::from_view(view, n, n);
  Vec3 p = Affine::rotate({0, 0, 1}, 30).point({0, 0.1, 0});
  Vec3 d = p - view.eye;
  double px = (dot(d, cam.r) / dot(d, cam.f) / cam.s + 1) / 2 * n;
  double py = (1 - dot(d, cam.u) / dot(d, cam.f) / cam.s) / 2 * n;
  ImageRequest r;
  r.width = r.height = 64;
  r.window = {static_cast<int64_t>(n), static_cast<int64_t>(n),
              static_cast<int64_t>(std::floor(px)) - 32, static_cast<int64_t>(std::floor(py)) - 32};
  RenderResult out = render(scene, view, render_settings(r));
  // Per row, the first lit pixel; the edge's slope in the image is tan(30°) or
  // its inverse, so a least-squares line through the transitions must fit each
  // within a pixel.
  std::vector<std::pair<double, double>> pts;
  for (int y = 0; y < r.height; ++y)
    for (int x = 1; x < r.width; ++x)
      if ((out.image.get(x - 1, y).x > 0) != (out.image.get(x, y).x > 0)) {
        pts.push_back({static_cast<double>(y), static_cast<double>(x)});
        break;
      }
  ASSERT_GT(pts.size(), 40u) << "the edge does not cross the window at zoom " << z;
  double sy = 0, sx = 0, syy = 0, sxy = 0, k = static_cast<double>(pts.size());
  for (auto [y, x] : pts) {
    sy += y;
    sx += x;
    syy += y * y;
    sxy += x * y;
  }
  double slope = (k * sxy - sx * sy) / (k * syy - sy * sy), icept = (sx - slope * sy) / k;
  double worst = 0;
  for (auto [y, x] : pts) worst = std::max(worst, std::fabs(x - (slope * y + icept)));
  EXPECT_LT(worst, 1.0) << "zoom " << z;
  EXPECT_NEAR(std::fabs(slope), std::tan(30 * std::numbers::pi / 180), 0.05) << "zoom " << z;
}

INSTANTIATE_TEST_SUITE_P(Zooms, DeepZoom, ::testing::Values(4, 20, 30));

// The empty-tile shortcut must never change a pixel: every tile it calls empty
// renders to exactly the background it would serve instead.
TEST(TileMath, EmptyTilesRenderToTheBackgroundExactly) {
  Scene city = load_builtin("city");
  int empty = 0, full = 0;
  for (int spp : {1, 3}) {
    for (int64_t y = 0; y < 8; ++y) {
      for (int64_t x = 0; x < 8; ++x) {
        ImageRequest r = tile_request({3, x, y}, spp, 0);
        r.width = r.height = 64;  // the same frustum test on a smaller window
        r.window.x0 += 96;
        r.window.y0 += 96;
        if (!window_misses_scene(city, city.views.front(), r)) {
          full++;
          continue;
        }
        empty++;
        RenderResult out = render(city, city.views.front(), render_settings(r));
        EXPECT_EQ(out.image.rgb, background_image(city, r).rgb) << "tile " << x << "," << y;
        EXPECT_EQ(out.counters.nodes_visited[0], 0u);
      }
    }
  }
  EXPECT_GT(empty, 10);
  EXPECT_GT(full, 10);
}

TEST(TileMath, TilesThatTouchTheSceneAreNotEmpty) {
  Scene city = load_builtin("city");
  const View& v = city.views.front();
  // The image centre looks at the city: every tile around it shows it.
  for (int z : {0, 5, 12, 30}) {
    int64_t mid = (int64_t{1} << z) / 2;
    EXPECT_FALSE(window_misses_scene(city, v, tile_request({z, mid, mid}, 1, 0))) << z;
  }
}

TEST(Etag, MatchesListsWeakTagsAndStar) {
  std::string tag = make_etag(0x1234abcdull, 7);
  EXPECT_EQ(tag, "\"000000001234abcd-g7\"");
  EXPECT_TRUE(etag_matches(tag, tag));
  EXPECT_TRUE(etag_matches("W/" + tag, tag));
  EXPECT_TRUE(etag_matches("\"x\", " + tag + " ,\"y\"", tag));
  EXPECT_TRUE(etag_matches(" * ", tag));
  EXPECT_FALSE(etag_matches("\"x\"", tag));
  EXPECT_FALSE(etag_matches("", tag));
  EXPECT_FALSE(etag_matches(make_etag(0x1234abcdull, 8), tag));
  Fingerprint a, b;
  a.add(std::string_view("ab")).add(std::string_view("c"));
  b.add(std::string_view("a")).add(std::string_view("bc"));
  EXPECT_NE(a.value(), b.value());
  EXPECT_NE(Fingerprint().add(0.0).value(), Fingerprint().add(-0.0).value());
}

Bytes bytes(size_t n, char c) {
  return std::make_shared<const std::string>(n, c);
}

TEST(TileCache, EvictsLeastRecentlyUsedWithinBudget) {
  TileCache cache(1000);
  int computed = 0;
  auto get = [&](const std::string& key) {
    return cache.get_or_compute(key, [&] {
      computed++;
      return bytes(200, key[0]);
    });
  };
  get("a");
  get("b");
  get("c");
  get("d");  // 4 × 201 bytes
  get("a");  // a hit: now the most recent
  EXPECT_EQ(computed, 4);
  get("e");  // over budget: b, the least recent, goes
  TileCacheCounters c = cache.counters();
  EXPECT_LE(c.bytes, 1000u);
  EXPECT_EQ(c.evictions, 1u);
  get("a");
  EXPECT_EQ(computed, 5);
  get("b");
  EXPECT_EQ(computed, 6);
  EXPECT_EQ(cache.counters().hits, 2u);
}

TEST(TileCache, ConcurrentRequestsForOneKeyComputeOnce) {
  TileCache cache(1 << 20);
  std::atomic<int> computed{0};
  std::vector<std::thread> threads;
  std::vector<Bytes> got(8);
  for (int i = 0; i < 8; ++i)
    threads.emplace_back([&, i] {
      got[i] = cache.get_or_compute("k", [&] {
        computed++;
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
        return bytes(10, 'x');
      });
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(computed, 1);
  for (const Bytes& b : got) EXPECT_EQ(*b, std::string(10, 'x'));
  EXPECT_EQ(cache.counters().coalesced + cache.counters().hits, 7u);
}

TEST(TileCache, FailureReachesWaitersAndIsNotStored) {
  TileCache cache(1 << 20);
  EXPECT_THROW(cache.get_or_compute("k", []() -> Bytes { throw std::runtime_error("no"); }),
               std::runtime_error);
  EXPECT_EQ(*cache.get_or_compute("k", [] { return bytes(3, 'y'); }), "yyy");
  TileCache none(0);  // a zero budget stores nothing
  int computed = 0;
  for (int i = 0; i < 3; ++i)
    none.get_or_compute("k", [&] {
      computed++;
      return bytes(3, 'z');
    });
  EXPECT_EQ(computed, 3);
}

TEST(RenderGate, RefusesBeyondTheQueueAndTimesOut) {
  RenderGate gate(1, 1);
  RenderGate::Admission why;
  auto far = Clock::now() + std::chrono::seconds(10);
  auto first = gate.enter(far, &why);
  ASSERT_TRUE(first);
  std::atomic<bool> second_admitted{false};
  std::thread waiter([&] {
    RenderGate::Admission w;
    auto s = gate.enter(far, &w);
    second_admitted = s.has_value();
  });
  while (gate.counters().queued == 0) std::this_thread::yield();
  EXPECT_FALSE(gate.enter(far, &why));  // one running, one waiting: full
  EXPECT_EQ(why, RenderGate::Admission::QueueFull);
  first.reset();  // the waiter gets the slot
  waiter.join();
  EXPECT_TRUE(second_admitted);
  auto held = gate.enter(far, &why);
  EXPECT_FALSE(gate.enter(Clock::now() + std::chrono::milliseconds(50), &why));
  EXPECT_EQ(why, RenderGate::Admission::TimedOut);
  RenderGate::Counters c = gate.counters();
  EXPECT_EQ(c.refused_full, 1u);
  EXPECT_EQ(c.timed_out, 1u);
  EXPECT_EQ(c.active, 1);
}

}  // namespace
}  // namespace boxwood

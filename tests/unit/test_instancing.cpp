// One definition placed several times: stored once, hit correctly in each
// place, and each placement is its own surface.
#include <gtest/gtest.h>

#include <set>

#include "core/reference.h"
#include "core/trace.h"
#include "scenes/scene_json.h"
#include "tests/support.h"

namespace boxwood {
namespace {

TEST(Instancing, SharedCuboidIsStoredOnceAndHitInEveryPlace) {
  test::SceneKit kit;
  Part cube = kit.builder.cuboid({1, 2, 0.5}, 0);
  size_t after_cube = kit.graph->size();  // 3 rectangles + 1 group
  EXPECT_EQ(after_cube, 4u);
  std::vector<Affine> places = {
      Affine::translate({10, 0, 0}),
      compose(Affine::translate({0, 10, 0}), Affine::rotate({0, 0, 1}, 30)),
      compose(Affine::translate({-10, 0, 3}),
              compose(Affine::rotate({1, 1, 0}, 45), Affine::scale({3, 0.5, 2}))),
  };
  std::vector<Placed> placed;
  for (const Affine& p : places) placed.push_back({cube, p});
  Part root = kit.builder.group(placed);
  EXPECT_EQ(kit.graph->size(), after_cube + 1);  // placing only wrote edges
  Scene s = kit.scene(root);
  EXPECT_EQ(s.counts.terminal_stored, 3u);
  EXPECT_EQ(s.counts.terminal_instanced, 18u);

  TraceCounters counters;
  Tracer tracer(s, counters);
  std::set<uint64_t> surfaces;
  test::Rng rng(5);
  for (const Affine& p : places) {
    WorldBox wb = world_box(p, {0.5, 1, 0.25});
    for (int i = 0; i < 200; ++i) {
      // From outside towards a point inside the placed cuboid.
      Vec3 target = p.point(rng.in_box({-0.4, -0.9, -0.2}, {0.4, 0.9, 0.2}));
      Vec3 o = target + rng.unit_vector() * 4;
      Ray r{o, target - o};
      Vec3 n_ref;
      double t_ref = world_hit(wb, r, 0, kInfinity, &n_ref);
      ASSERT_LT(t_ref, kInfinity);
      Hit h = tracer.nearest(RayType::Primary, r, 0, kInfinity, {});
      ASSERT_TRUE(h.found());
      EXPECT_TRUE(test::close_rel(h.t, t_ref, 1e-10)) << h.t << " vs " << t_ref;
      EXPECT_GT(dot(h.geom_normal, n_ref), 1 - 1e-9);  // outward, towards the eye
      surfaces.insert(h.surface);
    }
  }
  EXPECT_EQ(surfaces.size(), 18u);  // every face of every placement seen, each distinct
}

TEST(Instancing, JsonDefinitionReferencedTwiceIsStoredOnce) {
  const char* text = R"({
    "definitions": {
      "tile": {"type": "rect", "size": [1, 1]},
      "pair": {"type": "group", "children": [
        {"ref": "tile", "transform": [{"translate": [-1, 0, 0]}]},
        {"ref": "tile", "transform": [{"translate": [1, 0, 0]}]}]}
    },
    "root": [
      {"ref": "pair"},
      {"ref": "pair", "transform": [{"rotate": {"axis": [0, 0, 1], "degrees": 90}},
                                    {"translate": [0, 0, 5]}]}
    ]
  })";
  Scene s = load_scene_text(text, "inline", ".");
  EXPECT_EQ(s.counts.terminal_stored, 1u);
  EXPECT_EQ(s.counts.terminal_instanced, 4u);
  EXPECT_EQ(s.counts.stored, 3u);  // tile, pair, root group
  TraceCounters counters;
  Tracer tracer(s, counters);
  // The second pair is turned a quarter and lifted to z = 5: its tiles are at
  // (0, ±1, 5); below them the first pair's tiles are at (±1, 0, 0).
  Hit up = tracer.nearest(RayType::Primary, {{0, 1, 10}, {0, 0, -1}}, 0, kInfinity, {});
  ASSERT_TRUE(up.found());
  EXPECT_DOUBLE_EQ(up.t, 5);
  Hit down = tracer.nearest(RayType::Primary, {{1, 0, 10}, {0, 0, -1}}, 0, kInfinity, {});
  ASSERT_TRUE(down.found());
  EXPECT_DOUBLE_EQ(down.t, 10);
  EXPECT_NE(up.surface, down.surface);
  EXPECT_FALSE(tracer.nearest(RayType::Primary, {{0, 0, 10}, {0, 0, -1}}, 0, kInfinity, {})
                   .found());  // the gap between the tiles
}

}  // namespace
}  // namespace boxwood

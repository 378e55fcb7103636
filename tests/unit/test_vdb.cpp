// builtin:vdb through the working set: leaves are expanded only when pierced,
// and the image is the same for any cache budget (even one far under the
// expanded grid, which keeps evicting) and any thread count.
#include <gtest/gtest.h>

#include <cmath>

#include "core/effect_plan.h"
#include "core/reference.h"
#include "core/render.h"
#include "core/terminal.h"
#include "core/trace.h"
#include "core/vdb_fog.h"
#include "core/vdb_leaf.h"
#include "scenes/builtin.h"
#include "scenes/scene_json.h"
#include "store/working_set.h"
#include "tests/support.h"

namespace boxwood {
namespace {

struct Rendered {
  std::vector<float> rgb;
  CacheCounters cache;
};

Rendered render_vdb(const Scene& base, uint64_t budget, int threads) {
  Scene s = base;
  s.nodes = std::make_shared<WorkingSet>(base.nodes, WorkingSetOptions{.budget_bytes = budget});
  RenderSettings rs;
  rs.width = 80;
  rs.height = 60;
  rs.threads = threads;
  RenderResult r = render(s, s.views.at(0), rs);
  return {r.image.rgb, s.nodes->cache_counters()};
}

TEST(Vdb, SameImageWhateverTheBudgetOrThreads) {
  for (const char* spec : {"vdb", "vdb?refined=1"}) {
    SCOPED_TRACE(spec);
    Scene base = load_builtin(spec);
    Rendered whole = render_vdb(base, 0, 1);
    EXPECT_GT(whole.cache.expansions, 50u);
    EXPECT_EQ(whole.cache.evictions, 0u);
    Rendered tiny = render_vdb(base, 256 << 10, 2);
    EXPECT_LT(tiny.cache.budget_bytes, whole.cache.peak_bytes / 10);
    EXPECT_GT(tiny.cache.evictions, 0u);
    EXPECT_EQ(tiny.rgb, whole.rgb);
    EXPECT_EQ(render_vdb(base, 2 << 20, 8).rgb, whole.rgb);
  }
}

// Only leaves a ray pierces are expanded: a narrow view sees a few of them.
TEST(Vdb, ExpandsOnlyPiercedLeaves) {
  Scene s = load_builtin("vdb");
  uint64_t leaves = 0;
  for (NodeId id = 0;; ++id) {
    NodePtr n;
    try {
      n = s.nodes->get(id);
    } catch (const std::exception&) {
      break;
    }
    if (n->kind == NodeKind::Deferred && n->expander == kExpanderVdb) ++leaves;
  }
  EXPECT_GT(leaves, 500u);
  Rendered all = render_vdb(s, 0, 1);
  EXPECT_LT(all.cache.expansions, leaves);  // the far side is never expanded
  View narrow = s.views.at(0);
  narrow.fov = 3;
  Scene w = s;
  w.nodes = std::make_shared<WorkingSet>(s.nodes, WorkingSetOptions{});
  RenderSettings rs;
  rs.width = 16;
  rs.height = 12;
  render(w, narrow, rs);
  EXPECT_LT(w.nodes->cache_counters().expansions, leaves / 20);
}

// A leaf's expansion is one terminal holding its cells (a cell array); each
// cell is a surface of its own. The search meets the same cell, at the same
// t, as a brute-force pass over every leaf's every cell, also when the ray
// leaves a cell (exclude): then only that cell is skipped, not its leaf.
TEST(Vdb, SameHitsAsBruteForceOverEveryCell) {
  for (const char* spec : {"vdb?coarse=1", "vdb?coarse=1&refined=1"}) {
    SCOPED_TRACE(spec);
    Scene s = load_builtin(spec);
    TraceCounters counters;
    Tracer fast(s, counters);
    ReferenceTracer ref(s);
    test::Rng rng(11);
    int hits = 0, same_leaf_again = 0;
    for (int i = 0; i < 2000; ++i) {
      Vec3 o = rng.unit_vector() * 4.0;
      Ray r{o, normalize(rng.in_box({-1.2, -1.2, -1.2}, {1.2, 1.2, 1.2}) - o)};
      Hit f = fast.nearest(RayType::Primary, r, 0, kInfinity, Footprint{});
      Hit g = ref.nearest(r, 0, kInfinity);
      ASSERT_EQ(f.found(), g.found()) << "ray " << i;
      if (!f.found()) continue;
      ++hits;
      EXPECT_TRUE(test::close_rel(f.t, g.t, 1e-9)) << "ray " << i << ": " << f.t << " vs " << g.t;
      EXPECT_EQ(f.surface, g.surface) << "ray " << i;
      EXPECT_GT(dot(f.normal, g.normal), 1 - 1e-9);
      // From the hit on, without its cell: both agree again, and often the
      // next cell along the ray is close by, in the same leaf.
      Hit f2 = fast.nearest(RayType::Primary, r, 0, kInfinity, Footprint{}, f.surface);
      Hit g2 = ref.nearest(r, 0, kInfinity, f.surface);
      ASSERT_EQ(f2.found(), g2.found()) << "ray " << i;
      EXPECT_NE(f2.surface, f.surface);
      if (!f2.found()) continue;
      EXPECT_TRUE(test::close_rel(f2.t, g2.t, 1e-9)) << "ray " << i;
      EXPECT_EQ(f2.surface, g2.surface) << "ray " << i;
      if (f2.t - f.t < 0.04) ++same_leaf_again;  // within a voxel (0.04 at coarse=1)
    }
    EXPECT_GT(hits, 500);
    EXPECT_GT(same_leaf_again, 0);
  }
}

// The refined hit differs from the box hit only by less than a voxel: the
// images are close but not equal.
TEST(Vdb, RefinedAndBoxImagesDiffer) {
  Rendered box = render_vdb(load_builtin("vdb"), 0, 2);
  Rendered refined = render_vdb(load_builtin("vdb?refined=1"), 0, 2);
  EXPECT_NE(box.rgb, refined.rgb);
}

// Bad vdb definitions name the key at fault.
TEST(Vdb, DefinitionErrorsNameTheKey) {
  auto error_of = [](const std::string& def) {
    try {
      load_scene_text(R"({"materials": {"m": {}}, "definitions": {"g": )" + def +
                          R"(}, "root": [{"ref": "g"}]})",
                      "t.json", ".");
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of(R"({"type": "vdb"})").find("needs \"file\""), std::string::npos);
  EXPECT_NE(error_of(R"({"type": "vdb", "file": "builtin:vdb", "accuracy": "exact"})")
                .find("definitions.g.accuracy"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"type": "vdb", "file": "x.vdb", "voxel": 0.1})").find("voxel"),
            std::string::npos);
  EXPECT_NE(
      error_of(R"({"type": "vdb", "file": "builtin:vdb", "voxel": 7})").find("voxel must be from"),
      std::string::npos);
  EXPECT_NE(error_of(R"({"type": "vdb", "file": "builtin:fog", "fog": true, "material": "m"})")
                .find("extinction"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"type": "vdb", "file": "builtin:vdb", "fog": true})").find("extinction"),
            std::string::npos);
}

// A fog volume (the shape as a density grid) dims and tints what is behind
// it; with the volumes effect off it is not there, and a scene without a
// medium never plans for volumes.
TEST(VdbFog, MediumAbsorbsAndScattersOnlyWhenPlanned) {
  Scene fog = load_builtin("vdb?fog=1");
  EXPECT_TRUE(plan_effects(fog).volumes);
  EXPECT_FALSE(plan_effects(load_builtin("vdb")).volumes);
  Rendered with = render_vdb(fog, 0, 2);
  Scene off = fog;
  off.effects.volumes = false;
  EXPECT_FALSE(plan_effects(off).volumes);
  Rendered without = render_vdb(off, 0, 2);
  ASSERT_EQ(with.rgb.size(), without.rgb.size());
  size_t changed = 0;
  for (size_t i = 0; i < with.rgb.size(); ++i)
    if (std::fabs(with.rgb[i] - without.rgb[i]) > 1e-3) ++changed;
  EXPECT_GT(changed, with.rgb.size() / 20);  // the fog covers a good part of the view
  EXPECT_EQ(render_vdb(fog, 128 << 10, 8).rgb, with.rgb);
}

TEST(VdbFog, OpticalDepthIsDensityTimesLength) {
  // One brick of constant density 0.5 over 4 voxels along x, voxel size 1.
  std::vector<Material> mats{Material{}};
  MemoryGraph g;
  GraphBuilder b(g, mats);
  VdbLeafSamples s;
  for (int x = 0; x < kVdbSamples; ++x)
    for (int y = 0; y < kVdbSamples; ++y)
      for (int z = 0; z < kVdbSamples; ++z) s.at(x, y, z) = x <= 4 ? 0.5f : 0.0f;
  auto p = add_vdb_fog_brick(b, s, 0);
  ASSERT_TRUE(p);
  const Node& n = g.at(p->node);
  ASSERT_EQ(n.terminal, TerminalKind::FogBrick);
  ASSERT_EQ(check_terminal(n), "");
  double sum = 0;
  // Along x through the brick's frame: density 0.5 up to x = 4, then falling
  // linearly to 0 at x = 5.
  Ray r{p->def_to_node.point({-3, 4.2, 3.7}), {1, 0, 0}};
  march_fog(n, r, 0, kInfinity, [&](double, double dl) { sum += dl; });
  EXPECT_NEAR(sum, 0.5 * 4 + 0.25, 0.01);
}

}  // namespace
}  // namespace boxwood

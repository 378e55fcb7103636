// The hierarchy search against the brute-force reference over every terminal
// instance: random scenes (random groups of rectangles, polygons, point-boxes
// and cuboids under random rotations and non-uniform scales, nested several
// levels deep, with shared parts) and random rays. Both must find the same
// nearest surface at the same t, or a tie at equal t.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/reference.h"
#include "core/trace.h"
#include "scenes/builtin.h"
#include "tests/support.h"

namespace boxwood {
namespace {

constexpr double kRelT = 1e-9;

struct RandomScene {
  test::SceneKit kit;
  test::Rng rng;
  std::vector<Part> pool;  // built parts, placed again to share them

  explicit RandomScene(uint64_t seed) : rng(seed) {
    Material glass, red;
    glass.transmit = 0.5;
    red.diffuse = {0.8, 0.1, 0.1};
    kit.add_material(glass);
    kit.add_material(red);
  }

  // Half of the surfaces are glass (1), the rest opaque: default (0) or red (2).
  uint32_t material() {
    int k = rng.integer(0, 3);
    return k <= 1 ? 1u : (k == 2 ? 0u : 2u);
  }

  // A convex polygon: points at increasing angles on an ellipse, in a random
  // plane through a random point.
  Part polygon() {
    int n = rng.integer(3, 7);
    std::vector<double> angles;
    for (int i = 0; i < n; ++i)
      angles.push_back(2 * std::numbers::pi * (i + rng.uniform(0.1, 0.9)) / n);
    double a = rng.uniform(0.2, 2), b = rng.uniform(0.2, 2);
    Affine plane = rng.placement(1, 1, 1);
    std::vector<Vec3> pts;
    for (double th : angles) pts.push_back(plane.point({a * std::cos(th), b * std::sin(th), 0}));
    return kit.builder.polygon(pts, material());
  }

  Part leaf() {
    switch (rng.integer(0, 3)) {
      case 0:
        return kit.builder.rect(rng.uniform(0.1, 3), rng.uniform(0.1, 3), material());
      case 1:
        return polygon();
      case 2:
        return kit.builder.point_box(rng.in_box({-1, -1, -1}, {1, 1, 1}),
                                     rng.in_box({0.05, 0.05, 0.05}, {0.6, 0.6, 0.6}),
                                     rng.unit_vector(), material());
      default:
        return kit.builder.cuboid(rng.in_box({0.1, 0.1, 0.1}, {2, 2, 2}), material());
    }
  }

  Part group(int levels) {
    std::vector<Placed> children;
    int n = rng.integer(2, 7);
    for (int i = 0; i < n; ++i) {
      Part p;
      if (!pool.empty() && rng.chance(0.3)) {
        p = pool[static_cast<size_t>(rng.integer(0, static_cast<int>(pool.size()) - 1))];
      } else if (levels > 0 && rng.chance(0.7)) {
        p = group(levels - 1);
      } else {
        p = leaf();
      }
      pool.push_back(p);
      children.push_back({p, rng.placement(0.3, 3, 4)});
    }
    return kit.builder.group(children);
  }
};

// A ray: half of them from anywhere around the scene in any direction, half
// aimed at a random point of a random terminal instance.
Ray random_ray(test::Rng& rng, const Scene& s, const std::vector<TerminalInstance>& inst) {
  Vec3 lo, hi;
  scene_bounds(s, &lo, &hi);
  Vec3 pad = (hi - lo) * 0.5;
  Vec3 o = rng.in_box(lo - pad, hi + pad);
  if (rng.chance(0.5)) return {o, rng.unit_vector() * rng.uniform(0.1, 10)};
  const TerminalInstance& t =
      inst[static_cast<size_t>(rng.integer(0, static_cast<int>(inst.size()) - 1))];
  Vec3 local = rng.in_box(-t.node->half, t.node->half);
  Vec3 target = t.world_to_local.inverse()->point(local);
  return {o, normalize(target - o)};
}

// Checks one nearest-hit query of both paths; returns whether it hit.
bool agree(Tracer& fast, const ReferenceTracer& ref, const Ray& r, double tmin, double tmax,
           uint64_t exclude, int ray) {
  Hit f = fast.nearest(RayType::Primary, r, tmin, tmax, Footprint{}, exclude);
  Hit g = ref.nearest(r, tmin, tmax, exclude);
  EXPECT_EQ(f.found(), g.found()) << "ray " << ray << " fast t " << f.t << " ref t " << g.t;
  if (!f.found() || !g.found()) return false;
  EXPECT_TRUE(test::close_rel(f.t, g.t, kRelT)) << "ray " << ray << ": " << f.t << " vs " << g.t;
  EXPECT_NE(f.surface, exclude);
  if (f.surface != g.surface) {
    // Only a tie: the fast path's surface is really there at the same t.
    double tf = ref.hit_t(f.surface, r, tmin, tmax);
    EXPECT_TRUE(test::close_rel(tf, g.t, kRelT)) << "ray " << ray << ": not a tie";
    return true;
  }
  EXPECT_EQ(f.material, g.material);
  EXPECT_EQ(f.depth, g.depth);
  EXPECT_GT(dot(f.normal, g.normal), 1 - 1e-9);
  EXPECT_GT(dot(f.geom_normal, g.geom_normal), 1 - 1e-9);
  return true;
}

void compare_on_random_rays(const Scene& s, uint64_t seed, int rays, int* hits) {
  TraceCounters counters;
  Tracer fast(s, counters);
  ReferenceTracer ref(s);
  ASSERT_GT(ref.instances().size(), 0u);
  test::Rng rng(seed);
  for (int i = 0; i < rays; ++i) {
    Ray r = random_ray(rng, s, ref.instances());
    // Mostly [0, ∞); some with a window, some excluding the surface first hit.
    double tmin = 0, tmax = kInfinity;
    uint64_t exclude = 0;
    if (i % 4 == 1) {
      tmin = rng.uniform(0, 5);
      tmax = tmin + rng.uniform(0, 20);
    } else if (i % 4 == 2) {
      exclude = ref.nearest(r, 0, kInfinity).surface;
    }
    if (agree(fast, ref, r, tmin, tmax, exclude, i)) ++*hits;
    if (::testing::Test::HasFailure()) return;  // one broken ray is enough to read
  }
}

class TraversalVsReference : public ::testing::TestWithParam<uint64_t> {};

TEST_P(TraversalVsReference, SameNearestHitOnRandomScenes) {
  RandomScene rs(GetParam());
  Part root = rs.group(4);
  Scene s = rs.kit.scene(root, rs.rng.placement(0.5, 2, 10));
  // Sharing really happened: more instances than terminals stored.
  EXPECT_GT(s.counts.terminal_instanced, s.counts.terminal_stored);
  EXPECT_GT(s.counts.depth, 3);
  int hits = 0;
  compare_on_random_rays(s, GetParam() * 31 + 1, 3000, &hits);
  std::printf("seed %llu: %llu terminals stored, %llu instanced, depth %d; %d of 3000 rays hit\n",
              static_cast<unsigned long long>(GetParam()),
              static_cast<unsigned long long>(s.counts.terminal_stored),
              static_cast<unsigned long long>(s.counts.terminal_instanced), s.counts.depth, hits);
  EXPECT_GT(hits, 900);  // the rays do meet the scene
}

TEST_P(TraversalVsReference, SameTransmittanceOnRandomScenes) {
  RandomScene rs(GetParam() + 100);
  Part root = rs.group(4);
  Scene s = rs.kit.scene(root);
  TraceCounters counters;
  Tracer fast(s, counters);
  ReferenceTracer ref(s);
  test::Rng rng(GetParam());
  Vec3 lo, hi;
  scene_bounds(s, &lo, &hi);
  int partial = 0, blocked = 0;
  for (int i = 0; i < 1500; ++i) {
    Ray r = random_ray(rng, s, ref.instances());
    double tmax = rng.uniform(0.1, 2) * length(hi - lo);
    double a = fast.transmittance(RayType::Shadow, r, 0, tmax, {}, 0);
    double b = ref.transmittance(r, 0, tmax, 0);
    ASSERT_NEAR(a, b, 1e-12) << "ray " << i;
    partial += a > 0 && a < 1;
    blocked += a == 0;
  }
  EXPECT_GT(partial, 5);  // through glass only
  EXPECT_GT(blocked, 100);
}

INSTANTIATE_TEST_SUITE_P(Seeds, TraversalVsReference, ::testing::Values(1, 2, 3, 4, 5, 6, 7, 8));

// The built-in city (60,000 terminal instances) seen from its default view.
TEST(TraversalVsReferenceCity, SameNearestHitOnCameraRays) {
  Scene s = load_builtin("city");
  TraceCounters counters;
  Tracer fast(s, counters);
  ReferenceTracer ref(s);
  EXPECT_EQ(ref.instances().size(), s.counts.terminal_instanced);
  const View& v = s.views.front();
  test::Rng rng(11);
  int hits = 0;
  for (int i = 0; i < 300; ++i) {
    Ray r = test::pixel_ray(v, 320, 240, rng.integer(0, 319), rng.integer(0, 239));
    if (agree(fast, ref, r, 0, kInfinity, 0, i)) ++hits;
    if (HasFailure()) break;
  }
  EXPECT_GT(hits, 100);
}

// The reference names instances the way the Tracer does.
TEST(Reference, PathIdsFollowExtendPath) {
  test::SceneKit kit;
  Part r = kit.builder.rect(1, 1, 0);
  Part g = kit.builder.group(
      std::vector<Placed>{{r, Affine::translate({-2, 0, 0})}, {r, Affine::translate({2, 0, 0})}});
  Scene s = kit.scene(g);
  auto inst = terminal_instances(s);
  ASSERT_EQ(inst.size(), 2u);
  EXPECT_EQ(inst[0].surface, extend_path(kRootPath, 0));
  EXPECT_EQ(inst[1].surface, extend_path(kRootPath, 1));
  EXPECT_EQ(inst[0].depth, 1);
  EXPECT_THROW(terminal_instances(s, 1), std::length_error);
}

}  // namespace
}  // namespace boxwood

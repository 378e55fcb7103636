// Numerically hard cases, each checked against the long-double world-space
// reference (core/reference.h): millimetre detail 100 km from the origin,
// a map with scale 1e-6 on one axis, flat boxes edge-on and at grazing angles,
// 64 nested edges, rays exactly through shared edges and corners, and
// secondary rays leaving rotated, scaled surfaces far from the origin.
#include <gtest/gtest.h>

#include <cmath>

#include "core/affine_long.h"
#include "core/reference.h"
#include "core/render.h"
#include "core/trace.h"
#include "tests/support.h"

namespace boxwood {
namespace {

// ---------------------------------------------------------------------------
// What the reference says of a ray, robust to perturbations of relative size
// `margin`: a hit (with its t and face normal) when the box shrunk by the
// margin is entered through the same face as the box itself and the box grown
// by it; a miss when even the grown box is missed; otherwise unsure.

enum class Seen { Hit, Miss, Unsure };

WorldBox scaled(WorldBox b, double k) {
  for (Vec3& a : b.axis) a = a * k;
  return b;
}

Seen classify(const WorldBox& box, const Ray& r, double margin, double* t, Vec3* n) {
  Vec3 n_in, n_out;
  double t_in = world_hit(scaled(box, 1 - margin), r, 0, kInfinity, &n_in);
  double t_out = world_hit(scaled(box, 1 + margin), r, 0, kInfinity, &n_out);
  *t = world_hit(box, r, 0, kInfinity, n);
  if (t_out == kInfinity) return Seen::Miss;
  if (t_in == kInfinity || *t == kInfinity) return Seen::Unsure;
  if (dot(n_in, *n) < 1 - 1e-9 || dot(n_out, *n) < 1 - 1e-9) return Seen::Unsure;
  return Seen::Hit;
}

struct Tally {
  int hits = 0, misses = 0;
};

// The fast path against the reference for one ray: returns what the reference
// saw, and the normal of the face it hit (facing the ray's origin).
Seen check_ray(Tracer& tracer, const WorldBox& box, const Ray& r, double margin, double rel_t,
               Tally* tally, Vec3* normal = nullptr) {
  double t;
  Vec3 n;
  Seen seen = classify(box, r, margin, &t, &n);
  if (normal) *normal = n;
  Hit h = tracer.nearest(RayType::Primary, r, 0, kInfinity, {});
  if (seen == Seen::Hit) {
    EXPECT_TRUE(h.found()) << "a crack: the reference hits at t = " << t;
    if (!h.found()) return seen;
    EXPECT_TRUE(test::close_rel(h.t, t, rel_t)) << h.t << " vs " << t;
    Vec3 ng = dot(r.d, h.geom_normal) < 0 ? h.geom_normal : -h.geom_normal;
    EXPECT_GT(dot(ng, n), 1 - 1e-6) << "normal";
    ++tally->hits;
  } else if (seen == Seen::Miss) {
    EXPECT_FALSE(h.found()) << "hit at t = " << h.t << " where the reference misses";
    ++tally->misses;
  }
  return seen;
}

// Rays from all around the box, aimed at random points inside it or near it.
Tally compare_random_rays(const Scene& s, const WorldBox& box, uint64_t seed, int n, double rel_t) {
  TraceCounters counters;
  Tracer tracer(s, counters);
  test::Rng rng(seed);
  double size = length(box.axis[0]) + length(box.axis[1]) + length(box.axis[2]);
  Tally tally;
  for (int i = 0; i < n && !::testing::Test::HasFailure(); ++i) {
    Vec3 k = rng.in_box({-1.2, -1.2, -1.2}, {1.2, 1.2, 1.2});
    Vec3 target = box.centre + box.axis[0] * k.x + box.axis[1] * k.y + box.axis[2] * k.z;
    Vec3 o = target + rng.unit_vector() * (size * rng.uniform(2, 20));
    check_ray(tracer, box, {o, (target - o) * rng.uniform(0.1, 3)}, 1e-7, rel_t, &tally);
  }
  return tally;
}

// Whitted's colour of a face of normal n (facing the eye) under the scene's
// directional lights, unshadowed, with reflections that see the background.
Color face_colour(const Scene& s, const Material& m, Vec3 n) {
  Color c = s.ambient * m.diffuse * m.ambient;
  for (const Light& l : s.lights) {
    double ndotl = dot(n, normalize(-l.direction));
    if (ndotl > 0) c += l.color * m.diffuse * ndotl;
  }
  if (s.effects.reflection) c += s.background * m.reflect;
  return c;
}

// A lone cuboid under a map, shadowed, reflective, lit by a directional light.
// It is convex: no ray leaving it can meet it again, so every face pixel has
// exactly its face's colour and any acne (a shadow or reflection ray re-hitting
// the cuboid) shows.
struct LoneCuboid {
  test::SceneKit kit;
  Material material;
  Scene scene;
  WorldBox box;

  LoneCuboid(Vec3 size, const Affine& place) {
    material.diffuse = {0.6, 0.5, 0.4};
    material.reflect = 0.3;
    uint32_t m = kit.add_material(material);
    Part cube = kit.builder.cuboid(size, m);
    Part placed = kit.builder.group(std::vector<Placed>{{cube, place}});
    scene = kit.scene(placed);
    scene.background = {0.2, 0.3, 0.4};
    Light sun;
    sun.kind = LightKind::Directional;
    sun.direction = {0.8, 0.3, -0.5};
    scene.lights.push_back(sun);
    scene.effects.shadows = true;
    scene.effects.reflection = true;
    scene.effects.max_depth = 3;
    box = world_box(place, size / 2);
  }

  // Renders and checks every pixel against the reference; returns the tally.
  Tally check_render(const View& v, int w, int h) {
    RenderSettings rs;
    rs.width = w;
    rs.height = h;
    RenderResult r = render(scene, v, rs);
    EXPECT_GT(r.counters.rays[static_cast<int>(RayType::Shadow)], 0u);
    EXPECT_GT(r.counters.rays[static_cast<int>(RayType::Reflection)], 0u);
    TraceCounters counters;
    Tracer tracer(scene, counters);
    Tally tally;
    for (int j = 0; j < h; ++j)
      for (int i = 0; i < w; ++i) {
        Ray ray = test::pixel_ray(v, w, h, i, j);
        Vec3 n;
        Seen seen = check_ray(tracer, box, ray, 1e-6, 1e-9, &tally, &n);
        if (seen == Seen::Unsure) continue;
        Color want = seen == Seen::Hit ? face_colour(scene, material, n) : scene.background;
        Color got = r.image.get(i, j);
        EXPECT_NEAR(got.x, want.x, 1e-5) << "pixel " << i << "," << j;
        EXPECT_NEAR(got.y, want.y, 1e-5) << "pixel " << i << "," << j;
        EXPECT_NEAR(got.z, want.z, 1e-5) << "pixel " << i << "," << j;
        if (::testing::Test::HasFailure()) return tally;
      }
    return tally;
  }
};

const Vec3 kFar{100000, 20000, 10};  // 100 km from the origin

TEST(Numerics, MillimetreCubeFarAwayFillsTheFrameWithoutCracksOrAcne) {
  LoneCuboid c({0.001, 0.001, 0.001}, Affine::translate(kFar));
  // One metre in front of its -x face, the field narrower than the face.
  View v{"face", kFar - Vec3{1, 0, 0}, kFar, {0, 0, 1}, 0.05};
  Tally t = c.check_render(v, 64, 48);
  EXPECT_EQ(t.hits, 64 * 48);  // every pixel on the face
}

TEST(Numerics, MillimetreCubeFarAwaySeenObliquely) {
  LoneCuboid c({0.001, 0.001, 0.001}, Affine::translate(kFar));
  View v{"corner", kFar + normalize(Vec3{-1, -0.7, 0.5}), kFar, {0, 0, 1}, 0.15};
  Tally t = c.check_render(v, 96, 72);
  EXPECT_GT(t.hits, 1000);
  EXPECT_GT(t.misses, 1000);
  EXPECT_GT(compare_random_rays(c.scene, c.box, 1, 3000, 1e-9).hits, 1000);
}

TEST(Numerics, RotatedScaledCuboidFarAwayHasNoAcne) {
  Affine place = compose(Affine::translate({-50000.5, 30000.25, 2000}),
                         compose(Affine::rotate({1, -2, 0.5}, 37), Affine::scale({3, 0.2, 1.5})));
  LoneCuboid c({1, 1, 1}, place);
  Vec3 centre = place.translation();
  View v{"near", centre + Vec3{-4, -6, 3}, centre, {0, 0, 1}, 30};
  Tally t = c.check_render(v, 128, 96);
  EXPECT_GT(t.hits, 1000);
}

TEST(Numerics, BoxUnderAMapWithScaleOneMillionthOnOneAxis) {
  // A 1 µm plate, turned and moved off the origin.
  Affine place = compose(Affine::translate({3, -2, 1}),
                         compose(Affine::rotate({0.3, 1, 0.2}, 25), Affine::scale({1, 1e-6, 1})));
  LoneCuboid c({1, 1, 1}, place);
  Tally t = compare_random_rays(c.scene, c.box, 2, 4000, 1e-9);
  EXPECT_GT(t.hits, 1000);
  EXPECT_GT(t.misses, 200);
  Vec3 centre = place.translation();
  View v{"plate", centre + Vec3{2, -2, 1.5}, centre, {0, 0, 1}, 40};
  EXPECT_GT(c.check_render(v, 64, 48).hits, 300);
}

// ---------------------------------------------------------------------------

TEST(Numerics, FlatBoxSeenExactlyEdgeOnIsMissedAndHidesNothing) {
  test::SceneKit kit;
  Part floor = kit.builder.rect(4, 4, 0);
  // A wall at x = 10 facing -x, behind the floor's edge.
  Part wall = kit.builder.rect(4, 4, 0);
  Part g = kit.builder.group(std::vector<Placed>{
      {floor, Affine::identity()},
      {wall, compose(Affine::translate({10, 0, 0}), Affine::rotate({0, 1, 0}, -90))}});
  Scene s = kit.scene(g);
  TraceCounters counters;
  Tracer tracer(s, counters);
  for (Vec3 d : {Vec3{1, 0, 0}, Vec3{1, 0.05, 0}, Vec3{1, -0.075, 0}}) {
    Hit h = tracer.nearest(RayType::Primary, {{-10, 0.5, 0}, d}, 0, kInfinity, {});
    ASSERT_TRUE(h.found());
    EXPECT_TRUE(test::close_rel(h.t, 20, 1e-12)) << h.t;  // the wall, through the floor's plane
    EXPECT_NEAR(h.geom_normal.x, -1, 1e-12);
  }
  // In the floor's plane but past the wall's edge: nothing at all.
  EXPECT_FALSE(
      tracer.nearest(RayType::Primary, {{-10, 0.5, 0}, {1, 1, 0}}, 0, kInfinity, {}).found());
}

// A tilted 2×2 rectangle seen at grazing angles: hits agree with the analytic
// plane intersection. The problem's own conditioning grows as 1/sin θ.
TEST(Numerics, FlatBoxAtGrazingAngles) {
  Affine place = compose(Affine::translate({5, -3, 2}), Affine::rotate({1, 1, 0.3}, 50));
  test::SceneKit kit;
  Scene s = kit.scene(kit.builder.group(std::vector<Placed>{{kit.builder.rect(2, 2, 0), place}}));
  WorldBox box = world_box(place, {1, 1, 0});
  TraceCounters counters;
  Tracer tracer(s, counters);
  test::Rng rng(9);
  for (double theta : {1e-2, 1e-4, 1e-6, 1e-8}) {
    Tally tally;
    for (int i = 0; i < 2000 && !HasFailure(); ++i) {
      Vec3 target{rng.uniform(-1.3, 1.3), rng.uniform(-1.3, 1.3), 0};
      double phi = rng.uniform(0, 6.3);
      Vec3 dir{std::cos(theta) * std::cos(phi), std::cos(theta) * std::sin(phi),
               (i % 2 ? -1 : 1) * std::sin(theta)};
      Vec3 o = place.point(target - dir * 2);
      Ray r{o, place.vector(dir)};
      check_ray(tracer, box, r, 1e-6, 1e-13 / theta + 1e-12, &tally);
    }
    EXPECT_GT(tally.hits, 500) << theta;
    EXPECT_GT(tally.misses, 200) << theta;
  }
}

// ---------------------------------------------------------------------------
// 64 nested edges, each a rotation, translation and non-uniform scale. The
// reference composes the world map in long double from the placements.

TEST(Numerics, ChainOfSixtyFourNestedEdgesMatchesTheComposedMap) {
  test::SceneKit kit;
  test::Rng rng(64);
  const Vec3 size{1, 0.6, 1.4};
  Part part = kit.builder.cuboid(size, 0);
  AffineLong world;
  for (int i = 0; i < 64; ++i) {
    Affine p = rng.placement(0.8, 1.25, 0.5);
    part = kit.builder.group(std::vector<Placed>{{part, p}});
    world = compose(AffineLong(p), world);  // the new edge is above the old ones
  }
  Scene s = kit.scene(part);
  EXPECT_EQ(s.counts.depth, 65);  // 64 placements and the cuboid's edge to a face
  WorldBox box;
  for (int i = 0; i < 3; ++i) {
    box.centre[i] = static_cast<double>(world.m[i][3]);
    for (int k = 0; k < 3; ++k)
      box.axis[k][i] = static_cast<double>(world.m[i][k] * static_cast<long double>(size[k] / 2));
  }
  Tally t = compare_random_rays(s, box, 3, 3000, 1e-9);
  EXPECT_GT(t.hits, 1000);
  EXPECT_GT(t.misses, 200);
}

// ---------------------------------------------------------------------------
// Rays exactly through the shared edges and corners of adjacent boxes hit one
// of them, never none.

// An 8×8 grid of unit rectangles tiling [-4, 4]² at z = 0, in rows.
Part tile_grid(test::SceneKit& kit) {
  Part tile = kit.builder.rect(1, 1, 0);
  std::vector<Placed> row, rows;
  for (int i = 0; i < 8; ++i) row.push_back({tile, Affine::translate({i - 3.5, 0, 0})});
  Part r = kit.builder.group(row);
  for (int j = 0; j < 8; ++j) rows.push_back({r, Affine::translate({0, j - 3.5, 0})});
  return kit.builder.group(rows);
}

void shoot_at_grid_lines(const Scene& s, const Affine& place, double rel_t) {
  TraceCounters counters;
  Tracer tracer(s, counters);
  // Dyadic eyes: with the identity placement every ray is exact.
  const Vec3 eyes[] = {{0.25, -7, 5}, {3, 3, 1}, {-2, 0.5, 0.125}, {-6, -6, 0.0078125}};
  int rays = 0;
  for (Vec3 e : eyes)
    for (int i = -3; i <= 3; ++i)
      for (int j = -3; j <= 3; ++j)
        for (Vec3 off : {Vec3{0, 0, 0}, Vec3{0.5, 0, 0}, Vec3{0, 0.5, 0}}) {
          Vec3 target = place.point(Vec3{double(i), double(j), 0} + off);
          Vec3 o = place.point(e);
          Hit h = tracer.nearest(RayType::Primary, {o, target - o}, 0, kInfinity, {});
          ASSERT_TRUE(h.found()) << "a crack at " << i + off.x << "," << j + off.y;
          EXPECT_TRUE(test::close_rel(h.t, 1, rel_t)) << h.t;
          ++rays;
        }
  EXPECT_EQ(rays, 4 * 49 * 3);
}

TEST(Numerics, RaysThroughSharedEdgesAndCornersOfATilingHitATile) {
  test::SceneKit kit;
  Part grid = tile_grid(kit);
  Scene s = kit.scene(grid);
  shoot_at_grid_lines(s, Affine::identity(), 1e-15);
  Affine far = compose(Affine::translate({12345.5, -9876.25, 500}),
                       compose(Affine::rotate({0.2, -0.4, 1}, 23), Affine::scale({1.5, 0.7, 1})));
  test::SceneKit kit2;
  Scene moved = kit2.scene(kit2.builder.group(std::vector<Placed>{{tile_grid(kit2), far}}));
  shoot_at_grid_lines(moved, far, 1e-9);
}

// Tiles placed one by one 2 km from the origin, each by its own edge, under a
// turn (a rotation by 33.7° and a scale of 0.9, with entries exact in binary,
// so that the tiles as defined share their edges exactly). Each edge's map is
// composed from steps at the kilometre's scale: rounding any step there would
// open cracks far wider than the tiles' own rounding.
TEST(Numerics, RaysThroughSharedEdgesOfSeparatelyPlacedTilesHitATile) {
  test::SceneKit kit;
  Part tile = kit.builder.rect(1, 1, 0);
  const Vec3 base{1000, 2000, 0};
  Affine turn = Affine::from_basis({0.75, 0.5, 0}, {-0.5, 0.75, 0}, {0, 0, 1}, {});
  std::vector<Placed> tiles;
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j)
      tiles.push_back({tile, compose(turn, Affine::translate(base + Vec3{i - 3.5, j - 3.5, 0}))});
  Scene s = kit.scene(kit.builder.group(tiles));
  TraceCounters counters;
  Tracer tracer(s, counters);
  int rays = 0;
  for (Vec3 e : {Vec3{0.25, -0.125, 5}, Vec3{-2, 1.5, 0.5}, Vec3{4, 4, 0.0625}})
    for (int i = -3; i <= 3; ++i)
      for (int j = -3; j <= 3; ++j)
        for (int m = 0; m < 16; ++m)  // along both grid lines through (i, j), exactly
          for (Vec3 off : {Vec3{m / 16.0, 0, 0}, Vec3{0, m / 16.0, 0}}) {
            Vec3 target = turn.point(base + Vec3{double(i), double(j), 0} + off);
            Vec3 o = turn.point(base + e);
            Hit h = tracer.nearest(RayType::Primary, {o, target - o}, 0, kInfinity, {});
            ASSERT_TRUE(h.found()) << "a crack at " << i + off.x << "," << j + off.y << " from "
                                   << e.x << "," << e.y << "," << e.z;
            EXPECT_TRUE(test::close_rel(h.t, 1, 1e-9)) << h.t;
            ++rays;
          }
  EXPECT_EQ(rays, 3 * 49 * 32);
}

TEST(Numerics, RaysThroughSharedEdgesAndCornersOfStackedCubesHitACube) {
  // A 3×3×3 block of unit cubes sharing faces, centred on the origin.
  test::SceneKit kit;
  Part cube = kit.builder.cuboid({1, 1, 1}, 0);
  std::vector<Placed> cubes;
  for (int x = -1; x <= 1; ++x)
    for (int y = -1; y <= 1; ++y)
      for (int z = -1; z <= 1; ++z)
        cubes.push_back({cube, Affine::translate({double(x), double(y), double(z)})});
  Affine place = compose(Affine::translate({-4000.5, 777.25, 31}), Affine::rotate({1, 2, 3}, 41));
  Scene s = kit.scene(kit.builder.group(cubes), place);
  TraceCounters counters;
  Tracer tracer(s, counters);
  // The points of each outer face where faces of adjacent cubes meet (corners
  // of four, edges of two), and its centre, from outside the face. (Points on
  // the block's own edges are only grazed, and may be missed by a rounding.)
  const double g[] = {-0.5, 0, 0.5};
  int rays = 0;
  for (int axis = 0; axis < 3; ++axis)
    for (double side : {-1.5, 1.5})
      for (double a : g)
        for (double b : g)
          for (Vec3 tilt : {Vec3{0.3, -0.2, 0.1}, Vec3{-0.4, 0.5, -0.6}}) {
            Vec3 target, out;
            target[axis] = side;
            target[(axis + 1) % 3] = a;
            target[(axis + 2) % 3] = b;
            out = tilt;
            out[axis] = side * 2;  // outside the face, looking back at it
            Vec3 o = place.point(target + out), wt = place.point(target);
            Hit h = tracer.nearest(RayType::Primary, {o, wt - o}, 0, kInfinity, {});
            ASSERT_TRUE(h.found())
                << "a crack at " << target.x << "," << target.y << "," << target.z;
            EXPECT_TRUE(test::close_rel(h.t, 1, 1e-9)) << h.t;
            ++rays;
          }
  EXPECT_EQ(rays, 3 * 2 * 9 * 2);
}

// ---------------------------------------------------------------------------
// Secondary rays leave a surface without meeting it again: from hit points on
// rotated, scaled cuboids far from the origin, rays into the half-space the
// surface faces, excluding it as the shader does, meet nothing of a convex
// cuboid.
TEST(Numerics, RaysLeavingASurfaceDoNotMeetItAgain) {
  test::Rng rng(77);
  int spawned = 0;
  for (int k = 0; k < 6; ++k) {
    Affine place = compose(Affine::translate(rng.in_box({-1e5, -1e5, -1e3}, {1e5, 1e5, 1e3})),
                           compose(Affine::rotate(rng.unit_vector(), rng.uniform(-180, 180)),
                                   Affine::scale(rng.in_box({0.1, 0.1, 0.1}, {5, 5, 5}))));
    LoneCuboid c({1, 1, 1}, place);
    TraceCounters counters;
    Tracer tracer(c.scene, counters);
    for (int i = 0; i < 200; ++i) {
      Vec3 target = place.point(rng.in_box({-0.5, -0.5, -0.5}, {0.5, 0.5, 0.5}));
      Vec3 o = target + rng.unit_vector() * 20;
      Ray r{o, normalize(target - o)};
      Hit h = tracer.nearest(RayType::Primary, r, 0, kInfinity, {});
      ASSERT_TRUE(h.found());
      Vec3 p = r.at(h.t);
      Vec3 ng = dot(r.d, h.geom_normal) < 0 ? h.geom_normal : -h.geom_normal;
      for (int j = 0; j < 20; ++j) {
        Vec3 d = rng.unit_vector();
        if (dot(d, ng) < 0) d = -d;
        if (dot(d, ng) < 1e-3) continue;  // (nearly) along the face: skip
        Hit again = tracer.nearest(RayType::Reflection, {p, d}, 0, kInfinity, {}, h.surface);
        EXPECT_FALSE(again.found()) << "re-hit at t = " << again.t << " surface "
                                    << (again.surface == h.surface ? "same" : "neighbour");
        EXPECT_EQ(tracer.transmittance(RayType::Shadow, {p, d}, 0, kInfinity, {}, h.surface), 1.0);
        ++spawned;
      }
      if (HasFailure()) return;
    }
  }
  EXPECT_GT(spawned, 20000);
}

}  // namespace
}  // namespace boxwood

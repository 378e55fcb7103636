// Affine maps: composition order, inverses, normals, and the invariant the
// whole design rests on: a ray carried into another frame keeps its t.
#include <gtest/gtest.h>

#include <cmath>

#include "core/affine.h"
#include "core/box.h"
#include "core/reference.h"
#include "core/terminal.h"
#include "tests/support.h"

namespace boxwood {
namespace {

void expect_near(Vec3 a, Vec3 b, double tol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

TEST(Affine, ComposeAppliesTheRightMapFirst) {
  test::Rng rng(1);
  for (int i = 0; i < 100; ++i) {
    Affine a = rng.placement(0.2, 5, 10), b = rng.placement(0.2, 5, 10);
    Vec3 p = rng.in_box({-3, -3, -3}, {3, 3, 3});
    expect_near(compose(a, b).point(p), a.point(b.point(p)), 1e-11);
    expect_near(compose(a, b).vector(p), a.vector(b.vector(p)), 1e-11);
  }
  // Not commutative: translate then scale differs from scale then translate.
  Affine t = Affine::translate({1, 0, 0}), s = Affine::scale({2, 2, 2});
  expect_near(compose(s, t).point({0, 0, 0}), {2, 0, 0}, 0);
  expect_near(compose(t, s).point({0, 0, 0}), {1, 0, 0}, 0);
}

TEST(Affine, InverseUndoesTheMap) {
  test::Rng rng(2);
  for (int i = 0; i < 100; ++i) {
    Affine a = rng.placement(0.01, 100, 1000);
    auto inv = a.inverse();
    ASSERT_TRUE(inv);
    Vec3 p = rng.in_box({-3, -3, -3}, {3, 3, 3});
    expect_near(inv->point(a.point(p)), p, 1e-9);
    Affine id = compose(*inv, a);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) EXPECT_NEAR(id.m[r][c], r == c ? 1 : 0, 1e-9);
  }
}

TEST(Affine, SingularOrNonFiniteMapsHaveNoInverse) {
  EXPECT_FALSE(Affine::scale({1, 0, 1}).inverse());
  Affine nan;
  nan.m[1][2] = std::nan("");
  EXPECT_FALSE(nan.inverse());
  EXPECT_FALSE(nan.is_finite());
  Affine inf = Affine::translate({kInfinity, 0, 0});
  EXPECT_FALSE(inf.inverse());
  // Collinear basis vectors.
  EXPECT_FALSE(Affine::from_basis({1, 2, 3}, {2, 4, 6}, {0, 0, 1}, {}).inverse());
}

TEST(Affine, QuarterTurnsAreExact) {
  Affine r = Affine::rotate({0, 0, 1}, 90);
  Vec3 p = r.point({1, 0, 0});
  EXPECT_EQ(p.x, 0);
  EXPECT_EQ(p.y, 1);
  EXPECT_EQ(p.z, 0);
  Affine half = Affine::rotate({1, 0, 0}, -180);
  EXPECT_EQ(half.point({0, 2, 3}).y, -2);
  EXPECT_EQ(half.point({0, 2, 3}).z, -3);
  // Right-handed: a small turn about z takes x towards y.
  EXPECT_GT(Affine::rotate({0, 0, 1}, 10).point({1, 0, 0}).y, 0);
}

TEST(Affine, TransposeVectorIsTheAdjoint) {
  test::Rng rng(3);
  for (int i = 0; i < 100; ++i) {
    Affine a = rng.placement(0.1, 10, 5);
    Vec3 v = rng.unit_vector(), w = rng.unit_vector();
    EXPECT_NEAR(dot(a.vector(v), w), dot(v, a.transpose_vector(w)), 1e-12);
  }
}

TEST(Affine, RayPointsMapWithTheirParameter) {
  test::Rng rng(4);
  for (int i = 0; i < 100; ++i) {
    Affine a = rng.placement(0.05, 20, 100);
    Ray r{rng.in_box({-5, -5, -5}, {5, 5, 5}), rng.unit_vector()};
    double t = rng.uniform(-10, 10);
    expect_near(transform(a, r).at(t), a.point(r.at(t)), 1e-9);
  }
}

// A box placed in the world by a rotation and a strongly non-uniform scale:
// t found in its frame equals the world-space analytic t.
TEST(Affine, HitTIsTheSameInEveryFrame) {
  test::Rng rng(5);
  const Vec3 half{0.5, 1.5, 0.25};
  int hits = 0;
  for (int i = 0; i < 2000; ++i) {
    Affine place = compose(rng.placement(0.01, 50, 20), Affine::scale({0.2, 3, 7}));
    Affine to_local = *place.inverse();
    WorldBox wb = world_box(place, half);
    Vec3 target = place.point(rng.in_box(-half, half));
    Vec3 o = target + rng.unit_vector() * rng.uniform(5, 500);
    Ray world{o, (target - o) * rng.uniform(0.01, 10)};  // any length: t is not a distance
    // The whole line: the eye may be inside a box this large.
    Interval iv;
    ASSERT_TRUE(slab_test(half, transform(to_local, world), -kInfinity, kInfinity, &iv));
    double tw = world_hit(wb, world, -kInfinity, kInfinity);
    ASSERT_LT(tw, kInfinity);
    EXPECT_TRUE(test::close_rel(iv.t0, tw, 1e-10)) << iv.t0 << " vs " << tw;
    ++hits;
  }
  EXPECT_EQ(hits, 2000);
}

TEST(Affine, RectangleHitTIsTheSameInEveryFrame) {
  test::Rng rng(6);
  Node rect;
  rect.kind = NodeKind::Terminal;
  rect.half = {2, 0.5, 0};
  for (int i = 0; i < 2000; ++i) {
    Affine place = compose(rng.placement(0.01, 50, 20), Affine::scale({5, 0.1, 1}));
    Vec3 local{rng.uniform(-1.9, 1.9), rng.uniform(-0.45, 0.45), 0};
    Vec3 target = place.point(local);
    Vec3 o = target + rng.unit_vector() * rng.uniform(1, 100);
    Ray world{o, target - o};
    double t;
    ASSERT_TRUE(intersect_terminal(rect, transform(*place.inverse(), world), 0, kInfinity, &t));
    EXPECT_TRUE(test::close_rel(t, 1.0, 1e-10)) << t;  // the target is at t = 1
    EXPECT_TRUE(
        test::close_rel(t, world_hit(world_box(place, rect.half), world, 0, kInfinity), 1e-10));
  }
}

// Carrying a ray down a chain of edges one map at a time (as the traversal
// does) agrees with carrying it by the composed map.
TEST(Affine, ChainOfEdgesAgreesWithTheComposedMap) {
  test::Rng rng(7);
  for (int i = 0; i < 200; ++i) {
    Ray r{rng.in_box({-10, -10, -10}, {10, 10, 10}), rng.unit_vector()};
    Ray step = r;
    Affine composed;
    for (int k = 0; k < 8; ++k) {
      Affine e = rng.placement(0.5, 2, 3);
      step = transform(e, step);
      composed = compose(e, composed);
    }
    Ray direct = transform(composed, r);
    double scale = length(direct.o) + length(direct.d);
    expect_near(step.o, direct.o, 1e-12 * scale);
    expect_near(step.d, direct.d, 1e-12 * scale);
  }
}

// Normals go back to the world by the transpose of the world→local map, and
// stay perpendicular to the surface under non-uniform scale.
TEST(Affine, NormalsMapByTheTranspose) {
  test::Rng rng(8);
  for (int i = 0; i < 200; ++i) {
    Affine place = compose(rng.placement(0.1, 10, 5), Affine::scale({0.3, 4, 1}));
    Affine to_local = *place.inverse();
    Vec3 n = normalize(to_local.transpose_vector({0, 0, 1}));
    // Tangents of the plane z = 0 in the world.
    EXPECT_NEAR(dot(n, normalize(place.vector({1, 0, 0}))), 0, 1e-12);
    EXPECT_NEAR(dot(n, normalize(place.vector({0, 1, 0}))), 0, 1e-12);
  }
}

}  // namespace
}  // namespace boxwood

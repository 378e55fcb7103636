// The slab test and the terminal test at their edge cases: zero direction
// components, rays through edges and corners, flat boxes, rays starting inside,
// clipping to [tmin, tmax], and never a NaN.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/box.h"
#include "core/terminal.h"
#include "tests/support.h"

namespace boxwood {
namespace {

constexpr Vec3 kUnit{1, 1, 1};
constexpr double kTol = 1e-12;
constexpr double kDenorm = std::numeric_limits<double>::denorm_min();

Interval slab(Vec3 half, Ray r, double tmin = 0, double tmax = kInfinity) {
  Interval iv;
  if (!slab_test(half, r, tmin, tmax, &iv)) return {};
  return iv;
}
bool pierces(Vec3 half, Ray r, double tmin = 0, double tmax = kInfinity) {
  Interval iv;
  return slab_test(half, r, tmin, tmax, &iv);
}

TEST(Slab, AxisParallelRayInsideTheOtherSlabs) {
  Interval iv = slab(kUnit, {{-5, 0.5, -0.25}, {1, 0, 0}});
  EXPECT_NEAR(iv.t0, 4, kTol);
  EXPECT_NEAR(iv.t1, 6, kTol);
  // -0.0 is a zero direction component too.
  iv = slab(kUnit, {{-5, 0.5, -0.25}, {2, -0.0, 0.0}});
  EXPECT_NEAR(iv.t0, 2, kTol);
  EXPECT_NEAR(iv.t1, 3, kTol);
}

TEST(Slab, AxisParallelRayOutsideASlabMisses) {
  EXPECT_FALSE(pierces(kUnit, {{-5, 1.5, 0}, {1, 0, 0}}));
  EXPECT_FALSE(pierces(kUnit, {{-5, 0, std::nextafter(-1.0, -2.0)}, {1, 0, 0}}));
  EXPECT_FALSE(pierces(kUnit, {{0, 0, 3}, {0, 0, 0}}));  // no direction at all, outside
}

TEST(Slab, AxisParallelRayOnAFaceOrAlongAnEdgeHitsTheClosedBox) {
  Interval face = slab(kUnit, {{-5, 1, 0}, {1, 0, 0}});
  EXPECT_NEAR(face.t0, 4, kTol);
  Interval edge = slab(kUnit, {{-5, 1, -1}, {1, 0, 0}});
  EXPECT_NEAR(edge.t0, 4, kTol);
  EXPECT_NEAR(edge.t1, 6, kTol);
}

TEST(Slab, DiagonalRayTouchingOnlyAnEdgeOrACornerHits) {
  // (-2 + t, 4 - t, 1) meets the box only at t = 3, at the corner (1, 1, 1).
  Interval corner = slab(kUnit, {{-2, 4, 1}, {1, -1, 0}});
  EXPECT_NEAR(corner.t0, 3, kTol);
  EXPECT_NEAR(corner.t1, 3, kTol);
  // (-2 + t, 4 - t, 0.3) touches the edge x = y = 1.
  Interval edge = slab(kUnit, {{-2, 4, 0.3}, {1, -1, 0}});
  EXPECT_NEAR(edge.t0, 3, kTol);
  // A fully diagonal ray through the corner (1, 1, 1) from outside.
  Interval diag = slab(kUnit, {{4, -2, 4}, {-1, 1, -1}});
  EXPECT_NEAR(diag.t0, 3, kTol);
  // Missing the corner by a millionth is a miss.
  EXPECT_FALSE(pierces(kUnit, {{-2, 4 + 1e-6, 1}, {1, -1, 0}}));
}

TEST(Slab, FlatBoxIsCrossedAtOneT) {
  Vec3 flat{1, 1, 0};
  Interval iv = slab(flat, {{0.3, 0.2, 5}, {0, 0, -1}});
  EXPECT_NEAR(iv.t0, 5, kTol);
  EXPECT_NEAR(iv.t1, 5, kTol);
  iv = slab(flat, {{0.3, 0.2, 5}, {0.1, 0.1, -2}});
  EXPECT_NEAR(iv.t0, 2.5, kTol);
  EXPECT_NEAR(iv.t1, 2.5, kTol);
}

TEST(Slab, FlatBoxSeenExactlyEdgeOn) {
  Vec3 flat{1, 1, 0};
  // In the plane: the slab test (a bound) is pierced along the rectangle...
  Interval iv = slab(flat, {{-5, 0.3, 0}, {1, 0, 0}});
  EXPECT_NEAR(iv.t0, 4, kTol);
  EXPECT_NEAR(iv.t1, 6, kTol);
  EXPECT_TRUE(pierces(flat, {{-5, 0.3, -0.0}, {1, 0, 0}}));
  // ...and the smallest step off the plane is outside it.
  EXPECT_FALSE(pierces(flat, {{-5, 0.3, kDenorm}, {1, 0, 0}}));
  EXPECT_FALSE(pierces(flat, {{-5, 0.3, -1e-300}, {1, 0, 0}}));
}

TEST(Slab, RayStartingInsideIsClippedToTmin) {
  Interval iv = slab(kUnit, {{0, 0, 0}, {0.5, 0, 0}});
  EXPECT_EQ(iv.t0, 0);
  EXPECT_NEAR(iv.t1, 2, kTol);
  iv = slab(kUnit, {{0.2, -0.1, 0.3}, {0.3, -0.2, 0.9}}, -kInfinity, kInfinity);
  EXPECT_LT(iv.t0, 0);
  EXPECT_GT(iv.t1, 0);
}

TEST(Slab, IntervalIsClippedToTminTmax) {
  Ray r{{-5, 0, 0}, {1, 0, 0}};  // inside for t in [4, 6]
  EXPECT_FALSE(pierces(kUnit, r, 0, 3.9));
  EXPECT_FALSE(pierces(kUnit, r, 6.1, kInfinity));
  Interval iv = slab(kUnit, r, 5, kInfinity);
  EXPECT_EQ(iv.t0, 5);
  EXPECT_NEAR(iv.t1, 6, kTol);
  iv = slab(kUnit, r, 0, 5.5);
  EXPECT_NEAR(iv.t0, 4, kTol);
  EXPECT_EQ(iv.t1, 5.5);
  // Behind the origin.
  EXPECT_FALSE(pierces(kUnit, {{5, 0, 0}, {1, 0, 0}}));
}

// The exact interval of the line in the box, in long double, for comparison.
bool exact_slab(Vec3 half, const Ray& r, long double* t0, long double* t1) {
  long double lo = -std::numeric_limits<long double>::infinity(), hi = -lo;
  for (int a = 0; a < 3; ++a) {
    long double o = r.o[a], d = r.d[a], h = half[a];
    if (d == 0) {
      if (o < -h || o > h) return false;
      continue;
    }
    long double tn = (-h - o) / d, tf = (h - o) / d;
    if (tn > tf) std::swap(tn, tf);
    lo = std::max(lo, tn);
    hi = std::min(hi, tf);
  }
  *t0 = lo;
  *t1 = hi;
  return lo <= hi;
}

// Components that break naive slab tests: zeros of both signs, denormals,
// values whose reciprocal overflows, huge values, and ordinary ones.
double awkward(test::Rng& rng, double h) {
  const double specials[] = {0.0,    -0.0,  kDenorm, -kDenorm, 1e-310, -1e-310, 1e-300,
                             -1e300, 1e300, h,       -h,       1.0,    -1.0};
  int k = rng.integer(0, 2 * static_cast<int>(std::size(specials)) - 1);
  if (k < static_cast<int>(std::size(specials))) return specials[k];
  return rng.uniform(-3, 3);
}

TEST(Slab, NeverNaNAndNeverLosesAnIntersection) {
  test::Rng rng(7);
  const Vec3 halves[] = {{1, 1, 1}, {1, 1, 0}, {0, 2, 0.5}, {1e-6, 3, 1e6}};
  int hits = 0;
  for (int i = 0; i < 200000; ++i) {
    Vec3 h = halves[i % 4];
    Ray r;
    for (int a = 0; a < 3; ++a) {
      r.o[a] = awkward(rng, h[a]);
      r.d[a] = awkward(rng, h[a]);
    }
    if (!(length(r.d) > 0)) continue;
    Interval iv;
    bool got = slab_test(h, r, -kInfinity, kInfinity, &iv);
    if (got) {
      ASSERT_FALSE(std::isnan(iv.t0) || std::isnan(iv.t1)) << i;
      ASSERT_LE(iv.t0, iv.t1);
    }
    long double e0, e1;
    // Only intervals a double can hold (t = -1e600 is a true but unrepresentable hit).
    if (exact_slab(h, r, &e0, &e1) && std::fabs(e0) < 1e300L && std::fabs(e1) < 1e300L) {
      ++hits;
      // The fast test may only widen the exact interval, never lose it. Its
      // widening is relative; among subnormal t (|t| < 2.2e-308) roundings are
      // absolute, so there the ends may be off by a few of the smallest doubles.
      ASSERT_TRUE(got) << "ray " << i << " lost";
      long double slack = 1e-18L * (std::fabs(e0) + std::fabs(e1)) + 4.0L * kDenorm;
      EXPECT_LE(iv.t0, e0 + slack) << i;
      EXPECT_GE(iv.t1, e1 - slack) << i;
    }
  }
  EXPECT_GT(hits, 10000);
}

TEST(Slab, AdjacentBoxesLeaveNoGapAtTheSharedFace) {
  // Boxes [-1, 1]³ and [1, 3] × [-1, 1]²; rays crossing the shared face x = 1.
  test::Rng rng(3);
  for (int i = 0; i < 20000; ++i) {
    Vec3 target{1, rng.uniform(-1, 1), rng.uniform(-1, 1)};
    Vec3 o = rng.in_box({-9, -9, -9}, {-2, 9, 9});
    Ray r{o, target - o};
    Interval a, b;
    ASSERT_TRUE(slab_test(kUnit, r, 0, kInfinity, &a));
    Ray shifted{o - Vec3{2, 0, 0}, r.d};
    ASSERT_TRUE(slab_test(kUnit, shifted, 0, kInfinity, &b));
    EXPECT_GE(a.t1, b.t0) << i;  // the first box's exit is not before the second's entry
  }
}

// Terminals use the slab test for point-boxes and a plane crossing for flat ones.

Node flat_terminal(double hu, double hv) {
  Node n;
  n.kind = NodeKind::Terminal;
  n.half = {hu, hv, 0};
  return n;
}

TEST(Terminal, FlatBoxSeenEdgeOnIsNotHit) {
  Node n = flat_terminal(1, 1);
  double t;
  EXPECT_FALSE(intersect_terminal(n, {{-5, 0.3, 0}, {1, 0, 0}}, 0, kInfinity, &t));
  EXPECT_FALSE(intersect_terminal(n, {{-5, 0.3, -0.0}, {1, 0.2, 0}}, 0, kInfinity, &t));
}

TEST(Terminal, RectangleIsHitOnItsEdgesAndCorners) {
  Node n = flat_terminal(1, 0.5);
  double t;
  ASSERT_TRUE(intersect_terminal(n, {{1, 0.5, 2}, {0, 0, -1}}, 0, kInfinity, &t));
  EXPECT_EQ(t, 2);
  ASSERT_TRUE(intersect_terminal(n, {{-1, 0.1, -3}, {0, 0, 1}}, 0, kInfinity, &t));
  EXPECT_EQ(t, 3);
  EXPECT_FALSE(intersect_terminal(n, {{1 + 1e-9, 0, 2}, {0, 0, -1}}, 0, kInfinity, &t));
  EXPECT_FALSE(intersect_terminal(n, {{0, 0, 2}, {0, 0, -1}}, 0, 1.5, &t));       // beyond tmax
  EXPECT_FALSE(intersect_terminal(n, {{0, 0, 2}, {0, 0, 1}}, 0, kInfinity, &t));  // behind
}

TEST(Terminal, PointBoxIsHitWhereTheRayEntersButNotFromInside) {
  Node n;
  n.kind = NodeKind::Terminal;
  n.half = {0.5, 0.5, 0.5};
  double t;
  ASSERT_TRUE(intersect_terminal(n, {{-2, 0, 0}, {1, 0, 0}}, 0, kInfinity, &t));
  EXPECT_NEAR(t, 1.5, kTol);
  EXPECT_FALSE(intersect_terminal(n, {{0, 0.1, 0}, {1, 0, 0}}, 0, kInfinity, &t));
  EXPECT_FALSE(intersect_terminal(n, {{-2, 0, 0}, {1, 0, 0}}, 1.6, kInfinity, &t));
}

}  // namespace
}  // namespace boxwood

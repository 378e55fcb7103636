// Polygons as flat boxes with extra half-plane bounds (the paper's figure 7):
// hit inside, missed outside the extra bounds though inside the rectangle, and
// refused when not a convex planar polygon.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/trace.h"
#include "tests/support.h"

namespace boxwood {
namespace {

// Signed distance of p from the boundary of the convex polygon `pts` (counter-
// clockwise in the xy plane): positive inside.
double inside_distance(const std::vector<Vec3>& pts, Vec3 p) {
  double d = kInfinity;
  for (size_t i = 0; i < pts.size(); ++i) {
    Vec3 a = pts[i], b = pts[(i + 1) % pts.size()];
    Vec3 e = normalize(b - a);
    d = std::min(d, e.x * (p.y - a.y) - e.y * (p.x - a.x));
  }
  return d;
}

// Shoots rays at random points of the polygon's bounding rectangle, the polygon
// placed by `place`, and checks hit ⇔ inside.
void check_polygon(const std::vector<Vec3>& pts, const Affine& place, uint64_t seed) {
  test::SceneKit kit;
  Part poly = kit.builder.polygon(pts, 0);
  EXPECT_FALSE(kit.graph->at(poly.node).bounds.empty());  // it has extra bounds
  Scene s = kit.scene(poly, place);
  TraceCounters counters;
  Tracer tracer(s, counters);
  Vec3 lo{kInfinity, kInfinity, 0}, hi = -lo;
  for (Vec3 p : pts) {
    lo = vmin(lo, p);
    hi = vmax(hi, p);
  }
  test::Rng rng(seed);
  int in = 0, out = 0;
  for (int i = 0; i < 4000; ++i) {
    Vec3 p = rng.in_box(lo, hi);
    p.z = 0;
    double d = inside_distance(pts, p);
    if (std::fabs(d) < 1e-9) continue;  // on the boundary: either answer is right
    Vec3 target = place.point(p);
    Vec3 o = place.point(p + Vec3{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(0.5, 3)});
    Hit h = tracer.nearest(RayType::Primary, {o, target - o}, 0, kInfinity, {});
    if (d > 0) {
      ASSERT_TRUE(h.found()) << "missed inside at " << p.x << "," << p.y;
      EXPECT_TRUE(test::close_rel(h.t, 1, 1e-9));
      ++in;
    } else {
      ASSERT_FALSE(h.found()) << "hit outside at " << p.x << "," << p.y;
      ++out;
    }
  }
  EXPECT_GT(in, 500);
  EXPECT_GT(out, 500);  // the extra bounds cut a real part of the rectangle
}

TEST(Polygon, TriangleIsHitInsideAndMissedOutsideItsHypotenuse) {
  std::vector<Vec3> tri = {{0, 0, 0}, {4, 0, 0}, {0, 3, 0}};
  check_polygon(tri, Affine::identity(), 1);
  check_polygon(tri,
                compose(Affine::translate({100, -50, 7}),
                        compose(Affine::rotate({1, 2, 3}, 37), Affine::scale({2, 0.5, 1}))),
                2);
}

TEST(Polygon, PentagonIsHitInsideAndMissedOutside) {
  std::vector<Vec3> pent;
  for (int k = 0; k < 5; ++k) {
    double a = std::numbers::pi / 2 + 2 * std::numbers::pi * k / 5;
    pent.push_back({std::cos(a), std::sin(a), 0});
  }
  check_polygon(pent, Affine::identity(), 3);
  check_polygon(pent, compose(Affine::rotate({0, 1, 0}, 70), Affine::scale({1, 3, 1})), 4);
}

TEST(Polygon, JustInsideAndJustOutsideTheSlantedEdge) {
  std::vector<Vec3> tri = {{0, 0, 0}, {4, 0, 0}, {0, 3, 0}};
  test::SceneKit kit;
  Scene s = kit.scene(kit.builder.polygon(tri, 0));
  TraceCounters counters;
  Tracer tracer(s, counters);
  Vec3 n = normalize(Vec3{3, 4, 0});  // outward normal of the hypotenuse
  for (double a : {0.1, 0.5, 0.9}) {
    Vec3 on = Vec3{4, 0, 0} * (1 - a) + Vec3{0, 3, 0} * a;
    for (double eps : {1e-6, 1e-9}) {
      Vec3 in = on - n * eps, out = on + n * eps;
      EXPECT_TRUE(
          tracer.nearest(RayType::Primary, {in + Vec3{0, 0, 1}, {0, 0, -1}}, 0, kInfinity, {})
              .found());
      EXPECT_FALSE(
          tracer.nearest(RayType::Primary, {out + Vec3{0, 0, 1}, {0, 0, -1}}, 0, kInfinity, {})
              .found());
    }
  }
}

TEST(Polygon, AxisAlignedRectangleNeedsNoExtraBounds) {
  test::SceneKit kit;
  std::vector<Vec3> sq = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}};
  Part p = kit.builder.polygon(sq, 0);
  EXPECT_TRUE(kit.graph->at(p.node).bounds.empty());
  EXPECT_DOUBLE_EQ(p.half.x, 1);
  EXPECT_DOUBLE_EQ(p.half.y, 0.5);
}

TEST(Polygon, InvalidPolygonsThrow) {
  test::SceneKit kit;
  auto build = [&](std::vector<Vec3> pts) { kit.builder.polygon(pts, 0); };
  EXPECT_THROW(build({{0, 0, 0}, {1, 0, 0}, {1, 1, 0.1}, {0, 1, 0}}), std::invalid_argument)
      << "not planar";
  EXPECT_THROW(build({{0, 0, 0}, {2, 1, 0}, {4, 0, 0}, {2, 3, 0}}), std::invalid_argument)
      << "not convex";
  EXPECT_THROW(build({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}), std::invalid_argument) << "collinear";
  EXPECT_THROW(build({{0, 0, 0}, {1, 0, 0}, {1, 0, 0}, {0, 1, 0}}), std::invalid_argument)
      << "repeated point";
  EXPECT_THROW(build({{0, 0, 0}, {1, 1, 0}, {1, 0, 0}, {0, 1, 0}}), std::invalid_argument)
      << "self-intersecting";
  EXPECT_THROW(build({{0, 0, 0}, {1, 0, 0}}), std::invalid_argument) << "two points";
  EXPECT_THROW(build({{0, 0, 0}, {1, 0, 0}, {0, std::nan(""), 0}}), std::invalid_argument) << "NaN";
  EXPECT_THROW(build({{0, 0, 0}, {1, 0, 0}, {0, kInfinity, 0}}), std::invalid_argument)
      << "infinite";
}

}  // namespace
}  // namespace boxwood

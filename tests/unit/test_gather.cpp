// The AVX2 child test gives the scalar reference's bits exactly: the same
// children, entry distances and rays in the child frames, on random nodes with
// the hard cases mixed in (flat and zero boxes, axis-parallel rays, rays that
// start inside, touching and NaN-free grazing ones).
#include <gtest/gtest.h>

#include <cstring>

#include "core/gather.h"
#include "tests/support.h"

namespace boxwood {
namespace {

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

bool same_bits(Vec3 a, Vec3 b) {
  return same_bits(a.x, b.x) && same_bits(a.y, b.y) && same_bits(a.z, b.z);
}

std::vector<Edge> random_edges(test::Rng& r, int n) {
  std::vector<Edge> edges(static_cast<size_t>(n));
  for (Edge& e : edges) {
    e.to_child = r.chance(0.3) ? Affine::translate(r.in_box({-3, -3, -3}, {3, 3, 3}))
                               : r.placement(0.2, 5, 3);
    e.child_half = r.in_box({0, 0, 0}, {2, 2, 2});
    if (r.chance(0.3)) e.child_half[r.integer(0, 2)] = 0;  // flat
    if (r.chance(0.05)) e.child_half = {0, 0, 0};
  }
  return edges;
}

Ray random_ray(test::Rng& r) {
  Ray ray{r.in_box({-6, -6, -6}, {6, 6, 6}), r.unit_vector()};
  if (r.chance(0.3)) ray.d[r.integer(0, 2)] = 0;  // parallel to the parent's slabs
  if (r.chance(0.1)) ray.d = {0, 0, r.chance(0.5) ? 1.0 : -1.0};
  return ray;
}

TEST(Gather, Avx2GivesTheScalarBits) {
  if (!simd_available()) GTEST_SKIP() << "this CPU has no AVX2: only the scalar path runs here";
  test::Rng r(2026);
  size_t hits = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    std::vector<Edge> edges = random_edges(r, r.integer(1, 19));
    Ray ray = random_ray(r);
    double tmin = r.chance(0.5) ? 0 : r.uniform(-2, 2), tmax = r.chance(0.5) ? kInfinity : 8;
    std::vector<ChildHit> a, b;
    gather_children_scalar(edges, ray, tmin, tmax, a);
    gather_children_avx2(edges, ray, tmin, tmax, b);
    ASSERT_EQ(a.size(), b.size()) << "trial " << trial;
    for (size_t k = 0; k < a.size(); ++k) {
      ASSERT_EQ(a[k].edge, b[k].edge) << "trial " << trial;
      ASSERT_TRUE(same_bits(a[k].t0, b[k].t0)) << "trial " << trial;
      ASSERT_TRUE(same_bits(a[k].ray.o, b[k].ray.o) && same_bits(a[k].ray.d, b[k].ray.d));
    }
    hits += a.size();
  }
  EXPECT_GT(hits, 1000u);  // the cases are not all misses (2035 hits)
}

TEST(Gather, TouchingAndParallelRaysAreKept) {
  // A ray along a face of a box (parallel to that slab, inside it) and one
  // grazing an edge are hits in both paths; one just outside is not.
  std::vector<Edge> edges(4);
  for (Edge& e : edges) e.child_half = {1, 1, 1};
  edges[1].child_half = {1, 0, 1};  // flat
  std::vector<Ray> rays = {
      {{-5, 1, 0}, {1, 0, 0}}, {{-5, 1, 1}, {1, 0, 0}}, {{-5, 1.0000001, 0}, {1, 0, 0}}};
  for (const Ray& ray : rays) {
    std::vector<ChildHit> a, b;
    gather_children_scalar(edges, ray, 0, kInfinity, a);
    gather_children(edges, ray, 0, kInfinity, b);
    ASSERT_EQ(a.size(), b.size());
    for (size_t k = 0; k < a.size(); ++k) EXPECT_TRUE(same_bits(a[k].t0, b[k].t0));
  }
  std::vector<ChildHit> out;
  gather_children(edges, rays[0], 0, kInfinity, out);
  EXPECT_EQ(out.size(), 3u);  // the flat box at y = 0 is not on the ray at y = 1
  out.clear();
  gather_children(edges, rays[2], 0, kInfinity, out);
  EXPECT_EQ(out.size(), 0u);
}

}  // namespace
}  // namespace boxwood

// Automatic hierarchy construction: the hierarchy finds the same nearest hits
// as a brute-force search over every triangle, its cost model predicts the
// box tests rays really make, and it stays wide and shallow.
#include <gtest/gtest.h>

#include <numbers>

#include "core/reference.h"
#include "core/trace.h"
#include "scenes/auto_hierarchy.h"
#include "store/record.h"
#include "tests/mesh_support.h"

#include <tbb/task_arena.h>

namespace boxwood {
namespace {

using test::mesh_scene;
using test::Rng;
using test::TriMesh;
using test::write_file;

TriMesh soup_and_sphere() {
  TriMesh m = test::soup(1500, 7);
  TriMesh s = test::icosphere(3, 0.1, 3);
  uint32_t base = static_cast<uint32_t>(m.v.size());
  for (Vec3 p : s.v) m.v.push_back(p * 0.6 + Vec3{0.4, -0.2, 0.1});
  for (auto f : s.f) m.f.push_back({f[0] + base, f[1] + base, f[2] + base});
  return m;
}

TEST(MeshHierarchy, NearestHitsAgreeWithBruteForceOverAllTriangles) {
  TriMesh m = soup_and_sphere();
  write_file("agree.obj", test::obj_text(m));
  Scene s = mesh_scene(R"("file": "agree.obj")");
  ASSERT_EQ(s.counts.terminal_instanced, m.f.size());
  ReferenceTracer ref(s);
  TraceCounters counters;
  Tracer tracer(s, counters);
  Rng rng(11);
  const int rays = 10000;
  int same = 0, ties = 0, hits = 0, geometry = 0;
  for (int i = 0; i < rays; ++i) {
    Ray r{rng.in_box({-1.5, -1.5, -1.5}, {1.5, 1.5, 1.5}), rng.unit_vector()};
    Hit h = tracer.nearest(RayType::Primary, r, 0, kInfinity, {});
    Hit b = ref.nearest(r, 0, kInfinity);
    double mt = kInfinity;
    for (auto f : m.f) mt = std::min(mt, test::triangle_t(r, m.v[f[0]], m.v[f[1]], m.v[f[2]]));
    if (h.found()) ++hits;
    bool t_ok = h.found() == b.found() && (!h.found() || test::close_rel(h.t, b.t, 1e-9));
    if (t_ok && h.surface == b.surface)
      ++same;
    else if (t_ok && test::close_rel(ref.hit_t(h.surface, r, 0, kInfinity), b.t, 1e-9))
      ++ties;
    // Faces are held in single precision (core/face_array.h): their t is the
    // exact triangle's to about a float's precision of the face's place, over
    // the cosine of the ray's angle with it.
    double tol = h.found() ? 1e-5 / std::max(std::fabs(dot(r.d, h.geom_normal)), 1e-3) : 0;
    if (h.found() == (mt < kInfinity) && (!h.found() || test::close_rel(h.t, mt, tol))) ++geometry;
  }
  EXPECT_GT(hits, rays / 4);  // the test means something
  EXPECT_GE(same + ties, rays * 9999 / 10000) << same << " same, " << ties << " ties";
  EXPECT_GE(geometry, rays * 9999 / 10000);
}

// Uniformly distributed lines through a sphere: a random direction, then a
// random point of the disc across it.
std::vector<Ray> lines_through_sphere(Vec3 c, double radius, int n, uint64_t seed) {
  Rng rng(seed);
  std::vector<Ray> out;
  while (static_cast<int>(out.size()) < n) {
    Vec3 d = rng.unit_vector();
    Vec3 u = normalize(cross(d, std::fabs(d.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0}));
    Vec3 v = cross(d, u);
    double a = rng.uniform(-radius, radius), b = rng.uniform(-radius, radius);
    if (a * a + b * b <= radius * radius) out.push_back({c + u * a + v * b - d * (2 * radius), d});
  }
  return out;
}

struct Measured {
  double expected, all_hits, nearest;
};

// Box tests per ray over lines through a sphere (or, with radius 0, through
// the root box only): the model's, and counted when every pierced box is
// searched (transparent surfaces, as the model assumes) and when the
// nearest-hit search prunes.
Measured box_tests(Scene s, Vec3 centre, double radius) {
  std::vector<Ray> lines = lines_through_sphere(centre, radius, 4000, 5);
  double region = 4 * std::numbers::pi * radius * radius;
  if (radius == 0) {
    Vec3 lo, hi;
    scene_bounds(s, &lo, &hi);
    lines = lines_through_sphere((lo + hi) / 2, length(hi - lo) / 2, 20000, 5);
    std::erase_if(lines, [&](const Ray& r) {
      Interval iv;
      return !slab_test(s.root.child_half, transform(s.root.to_child, r), 0, kInfinity, &iv);
    });
    region = 0;
  }
  Measured m{expected_box_tests(*s.nodes, s.root, region), 0, 0};
  for (Material& mat : s.materials) mat.transmit = 1;
  TraceCounters c;
  Tracer t(s, c);
  for (const Ray& r : lines) {
    t.transmittance(RayType::Shadow, r, 0, kInfinity, {}, 0);
    t.nearest(RayType::Primary, r, 0, kInfinity, {});
  }
  m.all_hits = static_cast<double>(c.box_tests[1]) / static_cast<double>(lines.size());
  m.nearest = static_cast<double>(c.box_tests[0]) / static_cast<double>(lines.size());
  return m;
}

TEST(MeshHierarchy, CostModelPredictsTheBoxTestsOfRaysThroughTheRoot) {
  write_file("cost.obj", test::obj_text(soup_and_sphere()));
  Measured m = box_tests(mesh_scene(R"("file": "cost.obj")"), {}, 0);
  std::printf("box tests per ray: expected %.2f, measured %.2f (all hits), %.2f (nearest)\n",
              m.expected, m.all_hits, m.nearest);
  EXPECT_NEAR(m.all_hits / m.expected, 1.0, 0.05);
  EXPECT_LT(m.nearest, m.all_hits);
}

// A long thin mesh lying askew: oriented boxes hug it, axis-aligned ones do
// not. Both are measured on the same lines, through a sphere around it.
TEST(MeshHierarchy, OrientedBoxesNeedFewerTestsThanAxisAlignedOnesOnASkewMesh) {
  TriMesh m = test::icosphere(4, 0.02, 9);
  Affine skew = compose(Affine::rotate(normalize(Vec3{1, 2, 3}), 50), Affine::scale({8, 0.4, 0.3}));
  for (Vec3& p : m.v) p = skew.point(p);
  write_file("stick.obj", test::obj_text(m));
  Scene os = mesh_scene(R"("file": "stick.obj")");
  Scene as = mesh_scene(R"("file": "stick.obj", "hierarchy": {"oriented": false})");
  Measured oriented = box_tests(os, {}, 9);
  Measured aligned = box_tests(as, {}, 9);
  std::printf(
      "per line through a sphere of radius 9: oriented expected %.2f measured %.2f "
      "(nearest %.2f); axis-aligned expected %.2f measured %.2f (nearest %.2f)\n",
      oriented.expected, oriented.all_hits, oriented.nearest, aligned.expected, aligned.all_hits,
      aligned.nearest);
  EXPECT_NEAR(oriented.all_hits / oriented.expected, 1.0, 0.05);
  EXPECT_NEAR(aligned.all_hits / aligned.expected, 1.0, 0.05);
  EXPECT_LT(oriented.expected, 0.6 * aligned.expected);
  EXPECT_LT(oriented.all_hits, 0.6 * aligned.all_hits);
}

// The most children (a face array's faces counting as children) of any node,
// and the depth in levels of boxes (faces being the last).
int max_edges(NodeSource& nodes, NodeId id, int* depth) {
  NodePtr n = nodes.get(id);
  if (n->terminal == TerminalKind::FaceArray && n->kind == NodeKind::Terminal) {
    *depth = 1;
    return static_cast<int>(n->faces.size());
  }
  int most = static_cast<int>(n->children.size()), deepest = 0;
  for (const Edge& e : n->children) {
    int d = 0;
    most = std::max(most, max_edges(nodes, e.child, &d));
    deepest = std::max(deepest, d + 1);
  }
  *depth = deepest;
  return most;
}

TEST(MeshHierarchy, IsWideAndShallowWithTheOptionsGiven) {
  write_file("wide.obj", test::obj_text(test::icosphere(5, 0.05, 4)));  // 20480 triangles
  for (auto [branching, leaf] : {std::pair{8, 4}, std::pair{4, 8}, std::pair{16, 2}}) {
    Scene s = mesh_scene(R"("file": "wide.obj", "hierarchy": {"branching": )" +
                         std::to_string(branching) + R"(, "leaf": )" + std::to_string(leaf) + "}");
    int depth = 0;
    int widest = max_edges(*s.nodes, s.root.child, &depth);
    EXPECT_LE(widest, std::max(branching, leaf));
    // A balanced tree needs log_b(n / leaf) levels; allow a few more.
    double ideal = std::log(20480.0 / leaf) / std::log(static_cast<double>(branching));
    EXPECT_LE(depth, static_cast<int>(std::ceil(ideal)) + 4) << branching << "/" << leaf;
  }
}

TEST(MeshHierarchy, PathologicalSizesStillGiveAShallowHierarchy) {
  // Triangles growing in size and distance (over 6 decades): a surface-area
  // split peels them off one by one; past the SAH depth the builder halves by
  // count instead.
  TriMesh m;
  for (int i = 0; i < 3000; ++i) {
    double s = std::pow(1.005, i);
    uint32_t b = static_cast<uint32_t>(m.v.size());
    m.v.push_back({s, 0, 0});
    m.v.push_back({s * 1.01, 0, 0});
    m.v.push_back({s, s * 0.01, 0});
    m.f.push_back({b, b + 1, b + 2});
  }
  write_file("growing.obj", test::obj_text(m));
  Scene s = mesh_scene(R"("file": "growing.obj")");
  EXPECT_LT(s.counts.depth, 60);
  TraceCounters c;
  Tracer t(s, c);
  for (int i : {0, 10, 500, 1777, 2999}) {
    double z = std::pow(1.005, i);
    Hit h = t.nearest(RayType::Primary, {{z * 1.002, z * 0.002, z}, {0, 0, -1}}, 0, kInfinity, {});
    ASSERT_TRUE(h.found()) << i;
    EXPECT_NEAR(h.t, z, z * 1e-6);  // faces in single precision
  }
}

// The build is parallel (plan and emit over subtrees, oneTBB), yet its graph
// does not depend on the thread count or the schedule: node for node, the
// same ids, maps, boxes and faces, as the store would encode them.
TEST(MeshHierarchy, TheSameGraphWhateverTheThreadCount) {
  TriMesh m = soup_and_sphere();
  TriMesh big = test::icosphere(5, 0.05, 4);
  uint32_t base = static_cast<uint32_t>(m.v.size());
  for (Vec3 p : big.v) m.v.push_back(p * 0.3 + Vec3{-0.5, 0.5, 0});
  for (auto f : big.f) m.f.push_back({f[0] + base, f[1] + base, f[2] + base});
  write_file("threads.obj", test::obj_text(m));
  std::vector<std::string> graphs;
  for (int threads : {1, 2, 8, 2}) {
    tbb::task_arena arena(threads);
    Scene s;
    arena.execute([&] { s = mesh_scene(R"("file": "threads.obj")"); });
    ByteWriter out;
    encode_edge(s.root, out);
    std::vector<NodeId> stack{s.root.child};
    while (!stack.empty()) {
      NodePtr n = s.nodes->get(stack.back());
      stack.pop_back();
      encode_node(*n, out);
      for (const Edge& e : n->children) stack.push_back(e.child);
    }
    graphs.push_back(out.take());
  }
  ASSERT_GT(graphs[0].size(), 22000u * 80);  // every face is in it
  for (size_t i = 1; i < graphs.size(); ++i) EXPECT_TRUE(graphs[i] == graphs[0]) << i;
}

}  // namespace
}  // namespace boxwood

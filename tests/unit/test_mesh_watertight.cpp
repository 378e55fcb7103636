// Watertight and robust: rays aimed exactly at the shared edges and vertices
// of a closed mesh never slip through, and rays spawned from a hit point never
// meet their own surface again (pbrt-v4's test: random triangles with
// coordinates spread log-uniformly over 10^-8 … 10^8).
#include <gtest/gtest.h>

#include <map>

#include "core/reference.h"
#include "core/shade.h"
#include "core/terminal.h"
#include "core/trace.h"
#include "tests/mesh_support.h"

namespace boxwood {
namespace {

using test::mesh_scene;
using test::Rng;
using test::TriMesh;
using test::write_file;

struct Aim {
  int rays = 0, missed = 0, early = 0, late = 0, doubled = 0;
};

// Rays from outside aimed at points of the edges and at the vertices of a
// convex mesh: each must hit at the aimed point. `to_world` is where the mesh
// is placed; `placement` the same as the scene's JSON transform. The rays
// start `distance` away (0: twice the mesh's size).
Aim aim_at_edges(const TriMesh& m, const Affine& to_world, const std::string& file,
                 const std::string& placement, double distance = 0) {
  Scene s = mesh_scene(R"("file": ")" + file + "\"", placement);
  ReferenceTracer ref(s);
  TraceCounters c;
  Tracer tracer(s, c);
  // Each target with the outward normals of the faces that meet there.
  std::map<std::pair<uint32_t, uint32_t>, std::vector<Vec3>> edges;
  std::vector<std::vector<Vec3>> at_vertex(m.v.size());
  for (auto f : m.f) {
    Vec3 n = normalize(cross(m.v[f[1]] - m.v[f[0]], m.v[f[2]] - m.v[f[0]]));
    for (int k = 0; k < 3; ++k) {
      edges[std::minmax(f[k], f[(k + 1) % 3])].push_back(n);
      at_vertex[f[k]].push_back(n);
    }
  }
  std::vector<std::pair<Vec3, std::vector<Vec3>>> targets;
  Rng rng(21);
  for (const auto& [e, normals] : edges)
    for (double frac : {0.5, rng.uniform(0, 1), rng.uniform(0, 1)})
      targets.push_back({m.v[e.first] + (m.v[e.second] - m.v[e.first]) * frac, normals});
  for (size_t i = 0; i < m.v.size(); ++i) targets.push_back({m.v[i], at_vertex[i]});

  Vec3 lo, hi;
  scene_bounds(s, &lo, &hi);
  double reach = distance > 0 ? distance : 2 * length(hi - lo);
  const double size = length(hi - lo);
  Aim out;
  Affine normal_map = *to_world.inverse();  // normals go by the inverse transpose
  for (const auto& [target, normals] : targets) {
    Vec3 p = to_world.point(target);
    // Arrive from outside every face that meets there, none of them grazing:
    // on a convex mesh the aimed point is then where the ray enters.
    Vec3 mean{0, 0, 0};
    std::vector<Vec3> world_normals;
    for (Vec3 n : normals) {
      world_normals.push_back(normalize(normal_map.transpose_vector(n)));
      mean += world_normals.back();
    }
    Vec3 d;
    bool ok = false;
    for (int tries = 0; tries < 100 && !ok; ++tries) {
      d = normalize(-normalize(mean) + rng.unit_vector() * 0.5);
      ok = true;
      for (Vec3 n : world_normals) ok = ok && dot(d, n) < -0.1;
    }
    if (!ok) continue;
    Ray r{p - d * reach, d};
    ++out.rays;
    Hit h = tracer.nearest(RayType::Primary, r, 0, kInfinity, {});
    // Faces are held in single precision in their leaf's frame, widened by a
    // millionth of its size (core/face_array.h): a hit's t is the exact one to
    // that much of the mesh's size, besides the double rounding of before.
    double slack = 1e-9 * (reach + max_component(abs(p))) + 1e-5 * size;
    if (!h.found())
      ++out.missed;
    else if (h.t < reach - slack)
      ++out.early;
    else if (h.t > reach + slack)
      ++out.late;
    // How many triangles meet the ray there (both sides of an edge overlap by
    // their rounding tolerance, so an edge ray may hit two at one t).
    int there = 0;
    for (const TerminalInstance& ti : ref.instances()) {
      double t;
      if (intersect_terminal(*ti.node, transform(ti.world_to_local, r), 0, kInfinity, &t) &&
          std::fabs(t - reach) <= slack)
        ++there;
    }
    if (there > 1) ++out.doubled;
  }
  return out;
}

TriMesh ellipsoid_far_from_its_origin() {
  // A convex, irregular closed mesh whose own coordinates are large (10^4)
  // against its size (~3): the frames of its triangles lose many bits.
  TriMesh m = test::icosphere(3, 0, 1);
  Affine a = compose(Affine::translate({1.25e4, -3.5e3, 7e3}),
                     compose(Affine::rotate({0.3, -1, 0.5}, 33), Affine::scale({3, 1.1, 0.7})));
  for (Vec3& p : m.v) p = a.point(p);
  return m;
}

TEST(MeshWatertight, RaysAtEdgesAndVerticesOfAClosedMeshNeverMiss) {
  TriMesh m = ellipsoid_far_from_its_origin();
  write_file("ellipsoid.obj", test::obj_text(m));
  Aim a = aim_at_edges(m, Affine::identity(), "ellipsoid.obj", "[]");
  std::printf("%d rays: %d missed, %d early, %d late, %d on two triangles\n", a.rays, a.missed,
              a.early, a.late, a.doubled);
  EXPECT_GT(a.rays, 6000);
  EXPECT_EQ(a.missed, 0);
  EXPECT_EQ(a.early, 0);
  EXPECT_EQ(a.late, 0);
}

TEST(MeshWatertight, AlsoUnderAFarRotatedScaledPlacement) {
  TriMesh m = ellipsoid_far_from_its_origin();
  write_file("ellipsoid2.obj", test::obj_text(m));
  Affine place = compose(Affine::translate({-2e5, 4e5, 1e5}),
                         compose(Affine::rotate({1, 1, 0}, 71), Affine::scale({40, 40, 40})));
  const char* json = R"([{"scale": 40}, {"rotate": {"axis": [1, 1, 0], "degrees": 71}},
                         {"translate": [-2e5, 4e5, 1e5]}])";
  Aim a = aim_at_edges(m, place, "ellipsoid2.obj", json);
  std::printf("%d rays: %d missed, %d early, %d late, %d on two triangles\n", a.rays, a.missed,
              a.early, a.late, a.doubled);
  EXPECT_EQ(a.missed, 0);
  EXPECT_EQ(a.early, 0);
  EXPECT_EQ(a.late, 0);
}

// Seen from far away (10^6 sizes off), the hit point's own rounding is what
// counts: the polygons' bounds take it as slack, so still no ray slips through.
TEST(MeshWatertight, AlsoForRaysFromFarAway) {
  TriMesh m = test::icosphere(3, 0, 1);
  Affine a = compose(Affine::rotate({0.3, -1, 0.5}, 33), Affine::scale({3, 1.1, 0.7}));
  for (Vec3& p : m.v) p = a.point(p);
  write_file("near_origin.obj", test::obj_text(m));
  Aim far = aim_at_edges(m, Affine::identity(), "near_origin.obj", "[]", 1e6);
  std::printf("%d rays: %d missed, %d early, %d late, %d on two triangles\n", far.rays, far.missed,
              far.early, far.late, far.doubled);
  EXPECT_EQ(far.missed, 0);
  EXPECT_EQ(far.early, 0);
  EXPECT_EQ(far.late, 0);
}

double log_uniform(Rng& rng) {
  return std::pow(10.0, rng.uniform(-8, 8));
}

TEST(MeshWatertight, SpawnedRaysNeverMeetTheirOwnTriangleAgain) {
  Rng rng(1234);
  int triangles = 0, spawned = 0, rehit = 0;
  for (int i = 0; i < 400 && triangles < 150; ++i) {
    TriMesh m;
    for (int k = 0; k < 3; ++k)
      m.v.push_back({log_uniform(rng), log_uniform(rng), log_uniform(rng)});
    m.f.push_back({0, 1, 2});
    write_file("reintersect.obj", test::obj_text(m));
    Scene s;
    try {
      s = mesh_scene(R"("file": "reintersect.obj")");
    } catch (const SceneError&) {
      continue;  // too thin to be a triangle in double: dropped as degenerate
    }
    TraceCounters c;
    Tracer tracer(s, c);
    double b0 = rng.uniform(0, 1), b1 = rng.uniform(0, 1 - b0);
    Vec3 target = m.v[0] * b0 + m.v[1] * b1 + m.v[2] * (1 - b0 - b1);
    Vec3 o{log_uniform(rng), log_uniform(rng), log_uniform(rng)};
    Ray r{o, normalize(target - o)};
    Hit h = tracer.nearest(RayType::Primary, r, 0, kInfinity, {});
    if (!h.found()) continue;  // missed by rounding: pbrt skips these too
    ++triangles;
    Vec3 p = r.at(h.t);
    double off = spawn_offset(r.o, p);
    for (int j = 0; j < 200; ++j) {
      Vec3 w = rng.unit_vector();
      Vec3 side = dot(w, h.geom_normal) > 0 ? h.geom_normal : -h.geom_normal;
      Ray out{p + side * off, w};
      ++spawned;
      // No exclusion by identity here: only the offset keeps the ray clear.
      if (tracer.nearest(RayType::Reflection, out, 0, kInfinity, {}).found()) ++rehit;
    }
  }
  std::printf("%d triangles, %d spawned rays, %d re-hits\n", triangles, spawned, rehit);
  EXPECT_GT(triangles, 100);
  EXPECT_EQ(rehit, 0);
}

// The same through a deep hierarchy and large coordinates: rays leaving a
// convex mesh on the side they arrived from meet nothing at all, with only
// the offset keeping them clear (no exclusion by identity).
TEST(MeshWatertight, RaysLeavingAConvexMeshMeetNothing) {
  TriMesh m = ellipsoid_far_from_its_origin();
  write_file("ellipsoid3.obj", test::obj_text(m));
  const char* placement = R"([{"rotate": {"axis": [0, 1, 1], "degrees": 20}},
                              {"translate": [3e3, 0, -1e3]}])";
  Scene s = mesh_scene(R"("file": "ellipsoid3.obj")", placement);
  Vec3 lo, hi;
  scene_bounds(s, &lo, &hi);
  Vec3 c = (lo + hi) / 2;
  double r = length(hi - lo);
  TraceCounters counters;
  Tracer tracer(s, counters);
  Rng rng(77);
  int hits = 0, spawned = 0, rehit = 0;
  for (int i = 0; i < 1000; ++i) {
    Ray ray{c + rng.unit_vector() * (2 * r), {}};
    ray.d = normalize(c + rng.unit_vector() * (0.1 * r) - ray.o);
    Hit h = tracer.nearest(RayType::Primary, ray, 0, kInfinity, {});
    if (!h.found()) continue;
    ++hits;
    Vec3 p = ray.at(h.t);
    Vec3 out = dot(ray.d, h.geom_normal) < 0 ? h.geom_normal : -h.geom_normal;
    double off = spawn_offset(ray.o, p);
    for (int j = 0; j < 50; ++j) {
      Vec3 w = rng.unit_vector();
      if (dot(w, out) < 0) w = -w;
      ++spawned;
      if (tracer.nearest(RayType::Reflection, {p + out * off, w}, 0, kInfinity, {}).found())
        ++rehit;
    }
  }
  std::printf("%d hits, %d spawned rays, %d re-hits\n", hits, spawned, rehit);
  EXPECT_GT(hits, 500);
  EXPECT_EQ(rehit, 0);
}

}  // namespace
}  // namespace boxwood

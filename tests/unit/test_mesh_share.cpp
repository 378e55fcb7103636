// Automatic sharing: copies of one piece — moved, turned, uniformly scaled —
// are found and stored once behind edges, and `boxwood info` says how many
// nodes that saved. Near misses (a moved vertex, a mirror image) stay apart.
#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>

#include "core/trace.h"
#include "scenes/scene_json.h"
#include "store/counts_json.h"
#include "tests/mesh_support.h"

namespace boxwood {
namespace {

using test::mesh_scene;
using test::Rng;
using test::TriMesh;
using test::write_file;

// A closed 12-triangle cube (its principal axes are ambiguous) and an
// irregular 80-triangle blob (they are not).
TriMesh cube() {
  TriMesh m;
  for (int i = 0; i < 8; ++i)
    m.v.push_back({i & 1 ? 0.5 : -0.5, i & 2 ? 0.5 : -0.5, i & 4 ? 0.5 : -0.5});
  m.f = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
         {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

// `copies` copies of `m`, each turned, moved and (when `scale`) resized, in
// one mesh: every copy shares no vertex with another.
TriMesh copies_of(const TriMesh& m, int copies, bool scale, uint64_t seed,
                  const std::function<void(int, TriMesh&)>& tweak = {}) {
  Rng rng(seed);
  TriMesh out;
  for (int c = 0; c < copies; ++c) {
    double s = scale ? rng.uniform(0.5, 2) : 1;
    Affine a = compose(Affine::translate(rng.in_box({-50, -50, -50}, {50, 50, 50})),
                       compose(Affine::rotate(rng.unit_vector(), rng.uniform(-180, 180)),
                               Affine::scale({s, s, s})));
    TriMesh one = m;
    for (Vec3& p : one.v) p = a.point(p);
    if (tweak) tweak(c, one);
    uint32_t base = static_cast<uint32_t>(out.v.size());
    out.v.insert(out.v.end(), one.v.begin(), one.v.end());
    for (auto f : one.f) out.f.push_back({f[0] + base, f[1] + base, f[2] + base});
  }
  return out;
}

// What `boxwood info --json` prints as "nodes".
nlohmann::json info_nodes(const std::string& scene_path) {
  return counts_to_json(load_scene_file(scene_path).counts);
}

TEST(MeshShare, ManyTurnedAndMovedCopiesInOneObjAreStoredOnce) {
  TriMesh blob = test::icosphere(1, 0.25, 5);
  TriMesh both = copies_of(blob, 40, false, 1);
  TriMesh cubes = copies_of(cube(), 30, true, 2);
  uint32_t base = static_cast<uint32_t>(both.v.size());
  both.v.insert(both.v.end(), cubes.v.begin(), cubes.v.end());
  for (auto f : cubes.f) both.f.push_back({f[0] + base, f[1] + base, f[2] + base});
  write_file("copies.obj", test::obj_text(both));
  std::string scene = write_file("copies.json", R"({"definitions": {"m": {"type": "mesh",
      "file": "copies.obj"}}, "root": [{"ref": "m"}]})");
  nlohmann::json nodes = info_nodes(scene);
  EXPECT_EQ(nodes["terminal_stored"], 80 + 12);  // each object once
  EXPECT_EQ(nodes["terminal_instanced"], 40 * 80 + 30 * 12);
  EXPECT_GT(nodes["merged"].get<int>(), 39 * 80 + 29 * 12);  // their terminals and more

  // Shared or not, the rays see the same surfaces.
  Scene shared = mesh_scene(R"("file": "copies.obj")");
  Scene apart = mesh_scene(R"("file": "copies.obj", "share": false)");
  EXPECT_EQ(apart.counts.terminal_stored, 40u * 80 + 30 * 12);
  EXPECT_EQ(apart.counts.merged, 0u);
  TraceCounters c;
  Tracer a(shared, c), b(apart, c);
  Rng rng(3);
  int hits = 0;
  for (int i = 0; i < 3000; ++i) {
    // Aimed at a point of a random triangle, from a random side.
    auto f = both.f[static_cast<size_t>(rng.integer(0, static_cast<int>(both.f.size()) - 1))];
    double b0 = rng.uniform(0, 1), b1 = rng.uniform(0, 1 - b0);
    Vec3 q = both.v[f[0]] * b0 + both.v[f[1]] * b1 + both.v[f[2]] * (1 - b0 - b1);
    Vec3 o = q + rng.unit_vector() * 30;
    Ray r{o, normalize(q - o)};
    Hit ha = a.nearest(RayType::Primary, r, 0, kInfinity, {});
    Hit hb = b.nearest(RayType::Primary, r, 0, kInfinity, {});
    ASSERT_EQ(ha.found(), hb.found()) << i;
    if (!ha.found()) continue;
    ++hits;
    // Faces in single precision, in frames of their own (core/face_array.h):
    // the same to a float's precision, over the cosine of the ray's angle.
    EXPECT_NEAR(ha.t, hb.t, 1e-6 * ha.t / std::max(std::fabs(dot(r.d, ha.geom_normal)), 1e-3));
    EXPECT_NEAR(dot(ha.geom_normal, hb.geom_normal), 1, 1e-9);
  }
  EXPECT_GT(hits, 2900);
}

TEST(MeshShare, CopiesRoundedToSixDecimalsStillMatchWithinTheTolerance) {
  TriMesh m = copies_of(test::icosphere(1, 0.25, 5), 10, false, 4);
  std::string obj = test::obj_text(m, 6);
  write_file("rounded.obj", obj);
  EXPECT_EQ(mesh_scene(R"("file": "rounded.obj")").counts.terminal_stored, 80u);
  // A tolerance below the rounding keeps them apart.
  EXPECT_EQ(
      mesh_scene(R"("file": "rounded.obj", "share": {"tolerance": 1e-9})").counts.terminal_stored,
      800u);
}

TEST(MeshShare, NearMissesAndMirrorImagesAreNotMerged) {
  TriMesh blob = test::icosphere(1, 0.25, 5);
  // Copy 3 has one vertex moved by a thousandth; copy 5 is mirrored (the
  // same faces, which no turn can give).
  TriMesh m = copies_of(blob, 8, false, 6, [](int c, TriMesh& one) {
    if (c == 3) one.v[7] = one.v[7] * 1.001;
    if (c == 5) {
      for (Vec3& p : one.v) p.x = -p.x;
    }
  });
  write_file("near.obj", test::obj_text(m));
  Scene s = mesh_scene(R"("file": "near.obj")");
  EXPECT_EQ(s.counts.terminal_stored, 3u * 80);
  EXPECT_EQ(s.counts.terminal_instanced, 8u * 80);
}

}  // namespace
}  // namespace boxwood

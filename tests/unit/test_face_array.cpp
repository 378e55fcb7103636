// Face arrays: many flat boxes in one terminal are met as the same faces are
// when each is a node under a group (same t, surface, normals and material,
// bit for bit, and the same light through glass), their faces come back as
// they went in, and a mesh of them renders from its store bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>

#include "core/gather.h"
#include "core/reference.h"
#include "core/render.h"
#include "core/terminal.h"
#include "core/trace.h"
#include "scenes/scene_json.h"
#include "store/build_store.h"
#include "store/node_store.h"
#include "tests/mesh_support.h"
#include "tests/store_support.h"

namespace boxwood {
namespace {

using test::same_bits;

// Faces in a unit cube: triangles, and convex polygons of up to seven corners
// (more bounds than a block holds inline), some with interpolated normals,
// half of them glass.
struct Faces {
  test::SceneKit kit;
  std::vector<FaceItem> items;
  std::vector<std::vector<Vec3>> corners;
  Vec3 lo{kInfinity, kInfinity, kInfinity}, hi = -lo;

  explicit Faces(uint64_t seed, int n) {
    Material glass;
    glass.transmit = 0.6;
    kit.add_material(glass);
    test::Rng r(seed);
    for (int i = 0; i < n; ++i) {
      int k = r.chance(0.6) ? 3 : r.integer(4, 7);
      Affine plane = r.placement(0.2, 1, 1);
      std::vector<Vec3> pts;
      double a = r.uniform(0.05, 0.3), b = r.uniform(0.05, 0.3);
      for (int j = 0; j < k; ++j) {
        double th = 2 * std::numbers::pi * (j + r.uniform(0.1, 0.9)) / k;
        pts.push_back(plane.point({a * std::cos(th), b * std::sin(th), 0}));
      }
      FaceItem f = kit.builder.face(pts, static_cast<uint32_t>(r.integer(0, 1)));
      if (r.chance(0.3)) {
        std::vector<Vec3> local, normals;
        for (Vec3 p : pts) {
          local.push_back(f.def_to_node.point(p));
          normals.push_back(normalize(Vec3{r.uniform(-0.3, 0.3), r.uniform(-0.3, 0.3), 1}));
        }
        set_normal_plane(f.node, local, normals);
      }
      for (Vec3 p : pts) lo = vmin(lo, p), hi = vmax(hi, p);
      corners.push_back(pts);
      items.push_back(std::move(f));
    }
  }

  // The faces as one face array, and as polygon nodes under a group with the
  // array's frame and box, each placed by its face's map as the array holds
  // it (its numbers rounded to floats and the face widened: core/face_array.h),
  // so the group is made of the very faces the array holds: both at the root,
  // so face i has the same path in each.
  Scene as_array() {
    std::vector<PlacedFace> placed;
    for (const FaceItem& f : items) placed.push_back({&f, {}});
    return kit.scene(kit.builder.face_array(placed, lo, hi));
  }
  Scene as_group(const Scene& array) {
    const Node& a = kit.graph->node(array.root.child);
    FaceArray fa = a.faces;
    Node g;
    g.kind = NodeKind::Interior;
    g.half = a.half;
    g.summary = a.summary;
    for (size_t i = 0; i < fa.size(); ++i) {
      Face f = fa[i];
      Node t;
      t.kind = NodeKind::Terminal;
      t.terminal = f.has_plane ? TerminalKind::NormalPlane : TerminalKind::Box;
      t.half = {f.hu, f.hv, 0};
      t.normal = f.normal;
      t.material = f.material;
      t.bounds = f.bounds;
      if (f.has_plane) t.params.assign(f.plane.begin(), f.plane.end());
      Summary sum = t.summary;
      NodeId id = kit.graph->add(std::move(t));
      g.children.push_back({f.to_face, id, {f.hu, f.hv, 0}, sum});
    }
    Scene s = array;
    s.root.child = kit.graph->add(std::move(g));
    s.counts = count_nodes(*kit.graph, s.root.child);
    return s;
  }
};

TEST(FaceArray, MeetsRaysAsTheSameFacesUnderAGroupDo) {
  Faces faces(3, 40);
  Scene array = faces.as_array(), group = faces.as_group(array);
  ASSERT_EQ(array.counts.terminal_stored, 40u);
  ASSERT_EQ(array.counts.stored, 1u);
  TraceCounters ca, cb;
  Tracer a(group, ca), b(array, cb);
  test::Rng r(5);
  int hits = 0, rays = 4000;
  for (int i = 0; i < rays; ++i) {
    // Aimed at a random point inside a random face (not at its edges, where
    // the group's per-face box test may cut a hit its tolerance admits).
    const auto& pts = faces.corners[static_cast<size_t>(r.integer(0, 39))];
    Vec3 target{0, 0, 0};
    for (Vec3 p : pts) target += p * (1.0 / static_cast<double>(pts.size()));
    target = target + (pts[0] - target) * r.uniform(0, 0.8);
    Vec3 o = r.in_box({-2, -2, -2}, {3, 3, 3});
    Ray ray{o, normalize(target - o)};
    uint64_t exclude = i % 3 == 0 ? a.nearest(RayType::Primary, ray, 0, kInfinity, {}).surface : 0;
    Hit x = a.nearest(RayType::Primary, ray, 0, kInfinity, {}, exclude);
    Hit y = b.nearest(RayType::Primary, ray, 0, kInfinity, {}, exclude);
    ASSERT_EQ(x.found(), y.found()) << "ray " << i;
    if (!x.found()) continue;
    ++hits;
    ASSERT_TRUE(same_bits(x.t, y.t)) << "ray " << i << ": " << x.t << " vs " << y.t;
    EXPECT_EQ(x.surface, y.surface) << "ray " << i;
    EXPECT_TRUE(same_bits(x.normal, y.normal)) << "ray " << i;
    EXPECT_TRUE(same_bits(x.geom_normal, y.geom_normal)) << "ray " << i;
    EXPECT_EQ(x.material, y.material) << "ray " << i;
    double tx = a.transmittance(RayType::Shadow, ray, 0, 10, {}, exclude);
    double ty = b.transmittance(RayType::Shadow, ray, 0, 10, {}, exclude);
    EXPECT_TRUE(same_bits(tx, ty)) << "ray " << i << ": " << tx << " vs " << ty;
    if (HasFailure()) return;
  }
  EXPECT_GT(hits, rays / 2);
}

// The AVX2 block test gives the scalar flat-box test's bits: the same faces
// met at the same t, on rays aimed inside faces, at their corners (where the
// tolerances decide) and just outside them, in their planes and along their axes, within varied
// [tmin, tmax], polygons with bounds past the inline ones included.
TEST(FaceArray, Avx2BlockTestGivesTheScalarBits) {
  if (!simd_available()) GTEST_SKIP() << "this CPU has no AVX2: only the scalar path runs here";
  Faces faces(6, 41);  // a last block of one face
  Scene array = faces.as_array();
  NodePtr n = array.nodes->get(array.root.child);
  const FaceArray& fa = n->faces;
  ASSERT_TRUE(fa.has_more_bounds());
  test::Rng r(11);
  size_t hits = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const auto& pts = faces.corners[static_cast<size_t>(r.integer(0, 40))];
    Vec3 target = pts[static_cast<size_t>(r.integer(0, static_cast<int>(pts.size()) - 1))];
    if (r.chance(0.5)) target = (target + pts[0]) * 0.5;
    // Just outside, where only the tolerances decide.
    if (r.chance(0.5)) target = target + (target - pts[0]) * std::pow(10.0, r.uniform(-15, -13));
    Vec3 o = r.in_box({-2, -2, -2}, {3, 3, 3});
    Ray ray{o, normalize(target - o)};
    if (r.chance(0.1)) ray.d[r.integer(0, 2)] = 0;
    if (r.chance(0.05)) ray = {target, normalize(pts[1] - pts[0])};  // in a face's plane
    double tmin = r.chance(0.5) ? 0 : r.uniform(-1, 2), tmax = r.chance(0.5) ? kInfinity : 3;
    for (size_t b = 0; b < fa.block_count(); ++b) {
      double ta[kFaceLanes], tb[kFaceLanes];
      int ma = face_block_hits_scalar(fa, b, ray, tmin, tmax, ta);
      int mb = face_block_hits_avx2(fa, b, ray, tmin, tmax, tb);
      ASSERT_EQ(ma, mb) << "trial " << trial << " block " << b;
      for (int k = 0; k < kFaceLanes; ++k)
        if (ma & (1 << k)) {
          ASSERT_TRUE(same_bits(ta[k], tb[k])) << "trial " << trial;
          ++hits;
        }
    }
  }
  EXPECT_GT(hits, 1500u);  // not all misses (2177 hits)
}

TEST(FaceArray, TheReferenceNamesAndFindsEachFace) {
  Faces faces(4, 25);
  Scene array = faces.as_array();
  ReferenceTracer ref(array);
  ASSERT_EQ(ref.instances().size(), 1u);  // one terminal instance, 25 surfaces
  TraceCounters c;
  Tracer fast(array, c);
  test::Rng r(8);
  int hits = 0;
  for (int i = 0; i < 2000; ++i) {
    Vec3 o = r.in_box({-2, -2, -2}, {3, 3, 3});
    Vec3 target = faces.corners[static_cast<size_t>(r.integer(0, 24))][0];
    Ray ray{o, normalize(target + r.in_box({-0.1, -0.1, -0.1}, {0.1, 0.1, 0.1}) - o)};
    Hit h = fast.nearest(RayType::Primary, ray, 0, kInfinity, {});
    Hit g = ref.nearest(ray, 0, kInfinity);
    ASSERT_EQ(h.found(), g.found());
    if (!h.found()) continue;
    ++hits;
    EXPECT_TRUE(same_bits(h.t, g.t));
    EXPECT_EQ(h.surface, g.surface);
    EXPECT_TRUE(same_bits(ref.hit_t(h.surface, ray, 0, kInfinity), h.t));
  }
  EXPECT_GT(hits, 200);
}

TEST(FaceArray, FacesComeBackAsTheyWentIn) {
  Faces faces(5, 9);
  Scene array = faces.as_array();
  NodePtr n = array.nodes->get(array.root.child);
  ASSERT_EQ(n->terminal, TerminalKind::FaceArray);
  ASSERT_EQ(n->faces.size(), 9u);
  EXPECT_EQ(check_terminal(*n), "");
  // The builder's faces: the polygons widened by face_reach, then rounded.
  const double w = face_reach(n->half);
  for (size_t i = 0; i < 9; ++i) {
    Face f = n->faces[i];
    const Node& src = faces.items[i].node;
    EXPECT_TRUE(same_bits(f.hu, double(float(src.half.x + w))));
    EXPECT_TRUE(same_bits(f.hv, double(float(src.half.y + w))));
    EXPECT_LE(f.bounds.size(), src.bounds.size());  // a bound within w of a side goes
    EXPECT_EQ(f.has_plane, src.terminal == TerminalKind::NormalPlane);
    EXPECT_TRUE(same_bits(f.normal, src.normal));
    EXPECT_EQ(f.material, src.material);
  }
  // Pushed faces come back with their numbers rounded to floats, the rest as
  // they were.
  FaceArray fa;
  for (size_t i = 0; i < 9; ++i) {
    Face in = n->faces[i];
    in.to_face.m[0][3] += 1e-9;  // not a float
    in.material = static_cast<uint32_t>(i % 3);
    fa.push_back(in);
    Face out = fa[i];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c)
        EXPECT_TRUE(same_bits(out.to_face.m[r][c], double(float(in.to_face.m[r][c]))));
    ASSERT_EQ(out.bounds.size(), in.bounds.size());
    for (size_t j = 0; j < in.bounds.size(); ++j)
      EXPECT_TRUE(same_bits(out.bounds[j].c, double(float(in.bounds[j].c))));
    EXPECT_EQ(out.material, in.material);
    EXPECT_TRUE(same_bits(out.normal, in.normal));
  }
  Node bad = *n;
  Face f = bad.faces[0];
  f.to_face.m[0][0] = std::nan("");
  bad.faces.push_back(f);
  EXPECT_NE(check_terminal(bad), "");
}

// A mesh with interpolated normals renders from its store bit for bit.
TEST(FaceArray, AMeshRendersFromItsStoreBitForBit) {
  test::TriMesh m = test::icosphere(3, 0.1, 6);
  std::string obj = test::obj_text(m);
  // Vertex normals: the radial direction, so faces get normal planes.
  std::string with_normals;
  for (Vec3 p : m.v) {
    Vec3 n = normalize(p);
    with_normals +=
        "vn " + std::to_string(n.x) + " " + std::to_string(n.y) + " " + std::to_string(n.z) + "\n";
  }
  for (size_t i = 0, start = 0; i < obj.size(); ++i) {
    if (obj[i] != '\n') continue;
    std::string line = obj.substr(start, i - start);
    start = i + 1;
    if (line.rfind("f ", 0) == 0) {
      int a, b, c;
      std::sscanf(line.c_str(), "f %d %d %d", &a, &b, &c);
      line = "f " + std::to_string(a) + "//" + std::to_string(a) + " " + std::to_string(b) + "//" +
             std::to_string(b) + " " + std::to_string(c) + "//" + std::to_string(c);
    }
    with_normals += line + "\n";
  }
  test::write_file("sphere_n.obj", with_normals);
  std::string text = R"({"definitions": {"m": {"type": "mesh", "file": "sphere_n.obj"}},
    "root": [{"ref": "m"}], "lights": [{"type": "point", "position": [3, -4, 5]}],
    "effects": {"shadows": true},
    "views": {"v": {"eye": [0.5, -3, 1], "look": [0, 0, 0], "fov": 40}}})";
  std::string dir = test::temp_dir().string();
  Scene mem = load_scene_text(text, "mesh.json", dir);
  std::string db = (test::temp_dir() / "mesh.db").string();
  build_store(db, [&](GraphSink& sink) { return load_scene_text(text, "mesh.json", dir, &sink); },
              {});
  RenderSettings rs;
  rs.width = 64;
  rs.height = 48;
  rs.threads = 2;
  Image want = render(mem, mem.views[0], rs).image;
  for (uint64_t budget : {uint64_t{1} << 16, uint64_t{0}}) {
    Scene st = open_store(db, {.budget_bytes = budget});
    EXPECT_EQ(st.counts.terminal_stored, mem.counts.terminal_stored);
    EXPECT_EQ(st.counts.bytes, mem.counts.bytes);
    EXPECT_TRUE(test::same_pixels(render(st, st.views[0], rs).image, want)) << budget;
  }
}

}  // namespace
}  // namespace boxwood

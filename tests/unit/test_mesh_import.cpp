// Mesh import: OBJ and glTF read into boxes — triangles, polygons kept whole or
// cut, materials, the glTF node tree and its instancing — and bad input of
// every kind turned into one clear error.
#include <gtest/gtest.h>

#include <cstring>

#include "core/trace.h"
#include "scenes/mesh_build.h"
#include "scenes/mesh_gltf.h"
#include "scenes/mesh_obj.h"
#include "tests/mesh_support.h"

namespace boxwood {
namespace {

using test::mesh_scene;
using test::write_file;

Hit shoot(const Scene& s, Vec3 o, Vec3 d) {
  TraceCounters c;
  Tracer t(s, c);
  return t.nearest(RayType::Primary, {o, d}, 0, kInfinity, {});
}

// Straight down onto the plane z = 0 at (x, y).
bool covers(const Scene& s, double x, double y) {
  return shoot(s, {x, y, 5}, {0, 0, -1}).found();
}

std::string error_of(const std::string& def) {
  try {
    mesh_scene(def);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

MeshStats stats_of(const std::string& path) {
  MeshFile f = read_obj(path);
  MemoryGraph g;
  std::vector<Material> mats{Material{}};
  GraphBuilder b(g, mats);
  MeshStats st;
  build_mesh(g, b, f, {}, 0, {}, &st, path);
  return st;
}

TEST(MeshObj, PolygonsAreKeptWholeOrCutAndNonConvexOnesKeepTheirNotch) {
  // A triangle, a convex quad, a convex pentagon (each one box), a non-planar
  // quad (two triangles) and an L-shaped hexagon (cut by ear clipping).
  std::string obj =
      "v 0 0 0\nv 1 0 0\nv 0 1 0\n"                               // 1-3
      "v 2 0 0\nv 3 0 0\nv 3 1 0\nv 2 1 0\n"                      // 4-7
      "v 4 0 0\nv 5 0 0\nv 5.5 0.5 0\nv 5 1 0\nv 4 1 0\n"         // 8-12
      "v 6 0 0\nv 7 0 0\nv 7 1 0.3\nv 6 1 0\n"                    // 13-16
      "v 8 0 0\nv 10 0 0\nv 10 1 0\nv 9 1 0\nv 9 2 0\nv 8 2 0\n"  // 17-22
      "f 1 2 3\nf 4 5 6 7\nf 8 9 10 11 12\nf 13 14 15 16\nf 17 18 19 20 21 22\n";
  std::string path = write_file("polygons.obj", obj);
  MeshStats st = stats_of(path);
  EXPECT_EQ(st.faces, 5u);
  EXPECT_EQ(st.polygons, 2u);
  EXPECT_EQ(st.triangulated, 2u);
  EXPECT_EQ(st.terminals, 1u + 1 + 1 + 2 + 4);
  Scene s = mesh_scene(R"("file": "polygons.obj")");
  EXPECT_TRUE(covers(s, 0.2, 0.2));
  EXPECT_FALSE(covers(s, 0.6, 0.6));  // beyond the triangle's hypotenuse
  EXPECT_TRUE(covers(s, 5.3, 0.5));   // the pentagon's point
  EXPECT_FALSE(covers(s, 5.45, 0.9));
  EXPECT_TRUE(covers(s, 8.5, 1.5));   // the L's upright
  EXPECT_TRUE(covers(s, 9.5, 0.5));   // and its foot
  EXPECT_FALSE(covers(s, 9.5, 1.5));  // not its notch
}

TEST(MeshObj, RelativeIndicesNormalsAndDegenerateFaces) {
  std::string obj =
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\n"
      "f -4//1 -3//1 -2//1\n"
      "f 1 3 4\n"
      "f 1 2 1\n"            // repeats a vertex: no area
      "f 1 2 2 2\n"          // collapses to a segment
      "v 2 0 0\nf 1 2 5\n";  // collinear
  std::string path = write_file("relative.obj", obj);
  MeshStats st = stats_of(path);
  EXPECT_EQ(st.faces, 5u);
  EXPECT_EQ(st.degenerate, 3u);
  EXPECT_EQ(st.terminals, 2u);
  Scene s = mesh_scene(R"("file": "relative.obj")");
  EXPECT_TRUE(covers(s, 0.7, 0.2));
  EXPECT_TRUE(covers(s, 0.2, 0.7));
  EXPECT_FALSE(covers(s, 1.5, 0.0001));
  // The file's normals shade the face (here all the same).
  write_file("tilted.obj",
             "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0.6 0 0.8\nvn 0.6 0 0.8\nvn 0.6 0 0.8\n"
             "f 1//1 2//2 3//3\n");
  Hit h = shoot(mesh_scene(R"("file": "tilted.obj")"), {0.2, 0.2, 5}, {0, 0, -1});
  ASSERT_TRUE(h.found());
  EXPECT_NEAR(h.normal.x, 0.6, 1e-12);
  EXPECT_NEAR(h.normal.z, 0.8, 1e-12);
  EXPECT_NEAR(h.geom_normal.z, 1, 1e-12);
}

// Vertex normals are interpolated across the face: at a corner the shading
// normal is that corner's, inside it is their barycentric blend (stores keep
// the fitted plane: StoreFormat.RecordsRoundTripBitForBit).
TEST(MeshObj, VertexNormalsAreInterpolated) {
  Vec3 n[3] = {normalize({0.6, 0, 0.8}), normalize({0, 0.6, 0.8}), {0, 0, 1}};
  std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  for (Vec3 v : n)
    obj +=
        "vn " + std::to_string(v.x) + " " + std::to_string(v.y) + " " + std::to_string(v.z) + "\n";
  write_file("smooth.obj", obj + "f 1//1 2//2 3//3\n");
  Scene s = mesh_scene(R"("file": "smooth.obj")");
  auto normal_at = [&](double u, double v) {
    Hit h = shoot(s, {u, v, 5}, {0, 0, -1});
    EXPECT_TRUE(h.found()) << u << "," << v;
    return h.normal;
  };
  auto expect_near = [](Vec3 a, Vec3 b, double tol) {
    EXPECT_LT(length(a - b), tol) << a.x << " " << a.y << " " << a.z;
  };
  // Coordinates went through "%f": six digits.
  expect_near(normal_at(1e-4, 1e-4), n[0], 1e-3);
  expect_near(normal_at(1 - 2e-4, 1e-4), n[1], 1e-3);
  expect_near(normal_at(1e-4, 1 - 2e-4), n[2], 1e-3);
  Vec3 blend = normalize(n[0] * 0.5 + n[1] * 0.25 + n[2] * 0.25);
  expect_near(normal_at(0.25, 0.25), blend, 1e-5);
  // From below, the normal turns to the side the ray comes from.
  Hit below = shoot(s, {0.25, 0.25, -5}, {0, 0, 1});
  ASSERT_TRUE(below.found());
  expect_near(below.normal, blend, 1e-5);  // the shader flips it against ng
  EXPECT_NEAR(below.geom_normal.z, 1, 1e-12);
}

TEST(MeshObj, MaterialsComeFromTheMtlUnlessTheSceneMapsThem) {
  write_file("two.mtl",
             "newmtl red\nKd 0.8 0.1 0.1\nKs 0.5 0.5 0.5\nNs 40\nillum 3\n"
             "newmtl glass\nKd 0 0 0\nd 0.25\nNi 1.4\n");
  write_file("two.obj",
             "mtllib two.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nv 3 0 0\nv 2 1 0\n"
             "usemtl red\nf 1 2 3\nusemtl glass\nf 4 5 6\n");
  Scene s = mesh_scene(R"("file": "two.obj")");
  Hit a = shoot(s, {0.2, 0.2, 5}, {0, 0, -1}), b = shoot(s, {2.2, 0.2, 5}, {0, 0, -1});
  ASSERT_TRUE(a.found() && b.found());
  const Material& red = s.materials.at(a.material);
  EXPECT_EQ(red.name, "two.obj:red");
  EXPECT_NEAR(red.diffuse.x, 0.8, 1e-12);
  EXPECT_NEAR(red.reflect, 0.5, 1e-12);
  EXPECT_EQ(red.shininess, 40);
  const Material& glass = s.materials.at(b.material);
  EXPECT_NEAR(glass.transmit, 0.75, 1e-12);
  EXPECT_NEAR(glass.ior, 1.4, 1e-12);

  std::string scene = R"({"materials": {"gold": {"diffuse": [1, 0.8, 0]}},
    "definitions": {"m": {"type": "mesh", "file": "two.obj", "materials": {"red": "gold"}}},
    "root": [{"ref": "m"}]})";
  Scene mapped = load_scene_text(scene, "t.json", test::temp_dir().string());
  EXPECT_EQ(mapped.materials.at(shoot(mapped, {0.2, 0.2, 5}, {0, 0, -1}).material).name, "gold");
  EXPECT_EQ(mapped.materials.at(shoot(mapped, {2.2, 0.2, 5}, {0, 0, -1}).material).name,
            "two.obj:glass");
}

TEST(MeshObj, BadFilesGiveOneClearError) {
  auto obj_error = [](const std::string& name, const std::string& text) {
    write_file(name, text);
    return error_of(R"("file": ")" + name + "\"");
  };
  EXPECT_NE(obj_error("b1.obj", "v 0 0 0\nv 1 0 abc\n").find("b1.obj:2: 'abc' is not a number"),
            std::string::npos);
  EXPECT_NE(obj_error("b2.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n").find("out of range"),
            std::string::npos);
  EXPECT_NE(obj_error("b3.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n").find("at least 3 corners"),
            std::string::npos);
  EXPECT_NE(obj_error("b4.obj", "v nan 0 0\n").find("NaN or infinite"), std::string::npos);
  EXPECT_NE(obj_error("b5.obj", "v inf 0 0\n").find("NaN or infinite"), std::string::npos);
  EXPECT_NE(obj_error("b6.obj", std::string("\x89PNG\r\n\x1a\n\0\0", 10)).find("not an OBJ"),
            std::string::npos);
  EXPECT_NE(obj_error("b7.obj", "mtllib nowhere.mtl\nv 0 0 0\n").find("nowhere.mtl: cannot open"),
            std::string::npos);
  EXPECT_NE(obj_error("b8.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl x\nf 1 2 3\n")
                .find("usemtl 'x' is not defined"),
            std::string::npos);
  EXPECT_NE(obj_error("b9.obj", "v 0 0 0\n").find("has no faces"), std::string::npos);
  EXPECT_NE(
      obj_error("b10.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n").find("no face with an area"),
      std::string::npos);
  EXPECT_NE(obj_error("b11.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/x 2 3\n").find("not an index"),
            std::string::npos);
  EXPECT_NE(error_of(R"("file": "missing.obj")").find("missing.obj: cannot open the mesh file"),
            std::string::npos);
  EXPECT_NE(error_of(R"("file": "x.ply")").find("unknown mesh format"), std::string::npos);
  EXPECT_NE(error_of(R"("file": "b1.obj", "hierarchy": {"branching": 1})").find("branching"),
            std::string::npos);
  EXPECT_NE(error_of(R"("file": "b1.obj", "colour": 1)").find("unknown key 'colour'"),
            std::string::npos);
  // The message names the scene and the definition too.
  EXPECT_NE(error_of(R"("file": "missing.obj")").find("test.json: definitions.m"),
            std::string::npos);
}

// Large is only hard: a third of a million triangles read from text, and
// every ray finds what a brute-force search over the file's triangles finds.
TEST(MeshObj, LargeFileIsReadWhole) {
  test::TriMesh m = test::icosphere(7, 0.05, 2);  // 327,680 triangles
  write_file("large.obj", test::obj_text(m));
  Scene s = mesh_scene(R"("file": "large.obj")");
  EXPECT_EQ(s.counts.terminal_instanced, m.f.size());
  TraceCounters c;
  Tracer t(s, c);
  test::Rng rng(8);
  int hits = 0;
  for (int i = 0; i < 100; ++i) {
    Ray r{rng.unit_vector() * 3, rng.unit_vector()};
    r.d = normalize(r.d * 0.3 - r.o * (1 / 3.0));  // mostly towards the mesh
    double best = kInfinity;
    for (auto f : m.f) best = std::min(best, test::triangle_t(r, m.v[f[0]], m.v[f[1]], m.v[f[2]]));
    Hit h = t.nearest(RayType::Primary, r, 0, kInfinity, {});
    ASSERT_EQ(h.found(), best < kInfinity) << i;
    if (h.found()) {
      EXPECT_NEAR(h.t, best, 1e-6 * best);  // faces in single precision (core/face_array.h)
    }
    hits += h.found();
  }
  EXPECT_GT(hits, 60);
}

// --- glTF -----------------------------------------------------------------

std::string base64(const std::string& bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    uint32_t n = static_cast<uint8_t>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) n |= static_cast<uint8_t>(bytes[i + 1]) << 8;
    if (i + 2 < bytes.size()) n |= static_cast<uint8_t>(bytes[i + 2]);
    out += k[(n >> 18) & 63];
    out += k[(n >> 12) & 63];
    out += i + 1 < bytes.size() ? k[(n >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? k[n & 63] : '=';
  }
  return out;
}

// A strip of `tris` triangles (unit squares cut in two) along x, its
// positions then indices in one buffer; `meshes` glTF meshes all draw it, and
// the nodes described by `nodes` place them, under one scene.
struct Gltf {
  std::string buffer;
  size_t positions = 0, indices = 0;
  int meshes = 1;
  std::vector<float> pos;
  std::vector<uint32_t> idx;

  explicit Gltf(int tris, int mesh_count = 1) : meshes(mesh_count) {
    for (int i = 0; i <= tris / 2; ++i) {
      float x = static_cast<float>(i);
      float v[6] = {x, 0, 0, x, 1, 0};
      pos.insert(pos.end(), v, v + 6);
    }
    for (uint32_t i = 0; i < static_cast<uint32_t>(tris / 2); ++i)
      idx.insert(idx.end(), {2 * i, 2 * i + 2, 2 * i + 1, 2 * i + 1, 2 * i + 2, 2 * i + 3});
    pack();
  }
  void pack() {
    buffer.assign(reinterpret_cast<const char*>(pos.data()), pos.size() * 4);
    buffer.append(reinterpret_cast<const char*>(idx.data()), idx.size() * 4);
    positions = pos.size() / 3;
    indices = idx.size();
  }
  std::string json(const std::string& nodes, const std::string& uri,
                   const std::string& extra_accessor = "") const {
    size_t pbytes = positions * 12;
    return R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],)"
           R"("nodes": )" +
           nodes + R"(, "meshes": [)" + mesh_list() +
           "],"
           R"("buffers": [{"byteLength": )" +
           std::to_string(buffer.size()) + (uri.empty() ? "" : R"(, "uri": ")" + uri + "\"") +
           R"(}],)"
           R"("bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": )" +
           std::to_string(pbytes) + R"(}, {"buffer": 0, "byteOffset": )" + std::to_string(pbytes) +
           R"(, "byteLength": )" + std::to_string(indices * 4) +
           R"(}],)"
           R"("accessors": [{"bufferView": 0, "componentType": 5126, "count": )" +
           std::to_string(positions) + R"(, "type": "VEC3")" + extra_accessor +
           R"(}, {"bufferView": 1, "componentType": 5125, "count": )" + std::to_string(indices) +
           R"(, "type": "SCALAR"}]})";
  }
  std::string mesh_list() const {
    std::string out;
    for (int i = 0; i < meshes; ++i)
      out += std::string(i ? ", " : "") +
             R"({"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]})";
    return out;
  }
  std::string embedded(const std::string& nodes) const {
    return json(nodes, "data:application/octet-stream;base64," + base64(buffer));
  }
  // The binary container: header, JSON chunk, BIN chunk (each 4-byte aligned).
  std::string glb(const std::string& nodes) const {
    std::string j = json(nodes, "");
    while (j.size() % 4) j += ' ';
    std::string bin = buffer;
    while (bin.size() % 4) bin += '\0';
    auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
    std::string out =
        "glTF" + u32(2) + u32(static_cast<uint32_t>(12 + 8 + j.size() + 8 + bin.size()));
    out += u32(static_cast<uint32_t>(j.size())) + "JSON" + j;
    out += u32(static_cast<uint32_t>(bin.size())) + std::string("BIN\0", 4) + bin;
    return out;
  }
};

// Node 0 holds two children drawing mesh 0: one moved up by 10, one turned a
// quarter about z and moved to x = 100.
const char* kTwoInstances =
    R"([{"children": [1, 2]}, {"mesh": 0, "translation": [0, 0, 10]},
        {"mesh": 0, "translation": [100, 0, 0], "rotation": [0, 0, 0.7071067811865476, 0.7071067811865476]}])";

TEST(MeshGltf, NodeTreeAndInstancingMapOntoTheGraph) {
  Gltf g(50);
  write_file("strip.gltf", g.embedded(kTwoInstances));
  Scene s = mesh_scene(R"("file": "strip.gltf")");
  EXPECT_EQ(s.counts.terminal_stored, 50u);      // the mesh is stored once
  EXPECT_EQ(s.counts.terminal_instanced, 100u);  // and drawn twice
  Hit up = shoot(s, {3.2, 0.2, 20}, {0, 0, -1});
  ASSERT_TRUE(up.found());
  EXPECT_NEAR(up.t, 10, 1e-6);  // faces in single precision (core/face_array.h)
  // The turned copy: (x, y) ↦ (100 − y, x).
  EXPECT_TRUE(shoot(s, {100 - 0.2, 3.2, 5}, {0, 0, -1}).found());
  EXPECT_FALSE(shoot(s, {100 + 0.2, 3.2, 5}, {0, 0, -1}).found());

  write_file("strip.glb", g.glb(kTwoInstances));
  Scene b = mesh_scene(R"("file": "strip.glb")");
  EXPECT_EQ(b.counts.terminal_instanced, 100u);
  EXPECT_NEAR(shoot(b, {3.2, 0.2, 20}, {0, 0, -1}).t, 10, 1e-6);
}

// Two glTF meshes with the same triangles, and two nodes with the same
// children placed alike: the second mesh and the second subtree are found to
// repeat the first and are stored once.
TEST(MeshGltf, RepeatedMeshesAndSubtreesAreStoredOnce) {
  Gltf g(50, 2);
  const char* nodes = R"([{"children": [1, 2]},
      {"children": [3, 4], "translation": [0, 0, 10]},
      {"children": [5, 6], "translation": [50, 0, 0], "rotation": [0, 0, 0.6, 0.8]},
      {"mesh": 0}, {"mesh": 1, "translation": [0, 2, 0]},
      {"mesh": 0}, {"mesh": 1, "translation": [0, 2, 0]}])";
  write_file("repeats.gltf", g.embedded(nodes));
  Scene s = mesh_scene(R"("file": "repeats.gltf")");
  EXPECT_EQ(s.counts.terminal_stored, 50u);
  EXPECT_EQ(s.counts.terminal_instanced, 200u);
  EXPECT_GT(s.counts.merged, 50u);  // mesh 1's triangles and more
  Scene apart = mesh_scene(R"("file": "repeats.gltf", "share": false)");
  EXPECT_EQ(apart.counts.terminal_stored, 100u);  // the file's own instancing only
  EXPECT_EQ(apart.counts.merged, 0u);
  EXPECT_LT(s.counts.stored, apart.counts.stored);
  for (Vec3 o : {Vec3{3.5, 0.5, 20}, Vec3{3.5, 2.5, 20}}) {
    Hit a = shoot(s, o, {0, 0, -1}), b = shoot(apart, o, {0, 0, -1});
    ASSERT_TRUE(a.found() && b.found());
    EXPECT_NEAR(a.t, 10, 1e-6);  // faces in single precision (core/face_array.h)
    EXPECT_NEAR(b.t, 10, 1e-6);
  }
}

TEST(MeshGltf, BadFilesGiveOneClearError) {
  Gltf g(4);
  const std::string nodes = R"([{"mesh": 0}])";
  auto gltf_error = [](const std::string& name, const std::string& text) {
    write_file(name, text);
    return error_of(R"("file": ")" + name + "\"");
  };
  EXPECT_NE(gltf_error("g1.gltf", "{\"asset\": ").find("g1.gltf"), std::string::npos);
  std::string missing = gltf_error("g2.gltf", g.json(nodes, "nowhere.bin"));
  EXPECT_NE(missing.find("g2.gltf"), std::string::npos) << missing;
  EXPECT_NE(missing.find("nowhere.bin"), std::string::npos) << missing;
  Gltf wrong = g;
  wrong.idx[5] = 99;  // past the 6 vertices
  wrong.pack();
  EXPECT_NE(gltf_error("g3.gltf", wrong.embedded(nodes)).find("index 99 is out of range"),
            std::string::npos);
  Gltf nan = g;
  nan.pos[4] = std::numeric_limits<float>::quiet_NaN();
  nan.pack();
  EXPECT_NE(gltf_error("g4.gltf", nan.embedded(nodes)).find("NaN or infinite"), std::string::npos);
  // An accessor claiming more vertices than its view holds.
  std::string text = g.embedded(nodes);
  std::string big = text;
  big.replace(big.find("\"count\": 6"), 10, "\"count\": 1000000000");
  EXPECT_NE(gltf_error("g5.gltf", big).find("past the end"), std::string::npos);
  EXPECT_NE(
      gltf_error("g6.gltf", g.embedded(R"([{"mesh": 0, "children": [0]}])")).find("reached twice"),
      std::string::npos);
  EXPECT_NE(
      gltf_error("g7.gltf", g.embedded(R"([{"mesh": 0, "scale": [0, 1, 1]}])")).find("singular"),
      std::string::npos);
  EXPECT_NE(gltf_error("g8.glb", "glTF\x02\0\0\0garbage").find("g8.glb"), std::string::npos);
}

// The glTF 2.0 schema's rules, which tinygltf let through: offsets of -4 or
// 1e20 (wrapped into huge sizes), a byteStride smaller than the element,
// "mesh": -1 (read as "no mesh"), a matrix of strings (read as absent).
TEST(MeshGltf, SpecRulesAreEnforced) {
  Gltf g(4);
  const std::string nodes = R"([{"mesh": 0}])";
  auto gltf_error = [](const std::string& name, const std::string& text) {
    write_file(name, text);
    return error_of(R"("file": ")" + name + "\"");
  };
  std::string good = g.embedded(nodes);
  auto with = [&](const std::string& from, const std::string& to) {
    std::string t = good;
    size_t at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return t.replace(at, from.size(), to);
  };
  struct Case {
    std::string text, expect;
  } cases[] = {
      {g.embedded(nodes).replace(good.find(R"("type": "VEC3")"), 14,
                                 R"("type": "VEC3", "byteOffset": -4)"),
       "accessors[0].byteOffset: must be an integer from 0"},
      {g.embedded(nodes).replace(good.find(R"("type": "VEC3")"), 14,
                                 R"("type": "VEC3", "byteOffset": 1e20)"),
       "accessors[0].byteOffset: must be an integer from 0"},
      {with(R"("byteOffset": 0,)", R"("byteOffset": -4,)"),
       "bufferViews[0].byteOffset: must be an integer from 0"},
      {with(R"("byteOffset": 0,)", R"("byteOffset": 1e20,)"),
       "bufferViews[0].byteOffset: must be an integer from 0"},
      {with(R"("byteOffset": 0,)", R"("byteOffset": 0, "byteStride": 4,)"),
       "byteStride is smaller than its accessor's element"},
      {with(R"("byteOffset": 0,)", R"("byteOffset": 0, "byteStride": 13,)"),
       "bufferViews[0].byteStride: must be a multiple of 4"},
      {g.embedded(R"([{"mesh": -1}])"), "nodes[0].mesh: must be an integer from 0"},
      {g.embedded(R"([{"mesh": 7}])"), "nodes[0].mesh: refers to a missing element"},
      {g.embedded(
           R"([{"mesh": 0, "matrix": ["a", "b", "c", "d", "e", "f", "g", "h", "i", "j", "k", "l", "m", "n", "o", "p"]}])"),
       "nodes[0].matrix: must be 16 finite numbers"},
      {g.embedded(R"([{"mesh": 0, "children": [-2]}])"), "nodes[0].children[0]"},
      {with(R"("componentType": 5126)", R"("componentType": 5127)"),
       "accessors[0].componentType: is not a glTF component type"},
      {with(R"("type": "VEC3")", R"("type": 3)"), "accessors[0].type: must be a string"},
      {with(R"("scene": 0)", R"("scene": 2)"), "the document.scene: refers to a missing element"},
  };
  for (size_t i = 0; i < std::size(cases); ++i) {
    std::string e = gltf_error("spec" + std::to_string(i) + ".gltf", cases[i].text);
    EXPECT_NE(e.find(cases[i].expect), std::string::npos) << i << ": " << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  }
  EXPECT_EQ(gltf_error("spec_good.gltf", good), "(no error)");
}

}  // namespace
}  // namespace boxwood

// Level sets against OpenVDB itself: hits agree with its LevelSetRayIntersector
// under uniform, non-uniform and general affine transforms, and bad .vdb input
// is refused by the real binary with one clear line. The one test file that
// includes OpenVDB (its headers are heavy).
#include <gtest/gtest.h>
#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Composite.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/LevelSetSphere.h>
#include <openvdb/tools/RayIntersector.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/trace.h"
#include "imageio/image_io.h"
#include "scenes/scene_json.h"
#include "store/working_set.h"
#include "tests/support.h"

namespace boxwood {
namespace {

namespace fs = std::filesystem;
using openvdb::FloatGrid;

fs::path temp_dir(const std::string& name) {
  fs::path d =
      fs::temp_directory_path() / ("boxwood_vdb_" + std::to_string(::getpid()) + "_" + name);
  fs::create_directories(d);
  return d;
}

// Two spheres joined, a third taken out: concave parts and a crease.
FloatGrid::Ptr test_shape() {
  openvdb::initialize();
  constexpr float kVoxel = 0.05f, kWidth = 3;
  auto a = openvdb::tools::createLevelSetSphere<FloatGrid>(1.0f, {0, 0, 0}, kVoxel, kWidth);
  auto b =
      openvdb::tools::createLevelSetSphere<FloatGrid>(0.6f, {0.9f, 0.2f, 0.3f}, kVoxel, kWidth);
  auto c =
      openvdb::tools::createLevelSetSphere<FloatGrid>(0.5f, {-0.5f, -0.7f, 0.4f}, kVoxel, kWidth);
  openvdb::tools::csgUnion(*a, *b);
  openvdb::tools::csgDifference(*a, *c);
  a->setGridClass(openvdb::GRID_LEVEL_SET);
  a->setName("surface");
  return a;
}

openvdb::math::Transform::Ptr vdb_transform(const Affine& a) {
  openvdb::Mat4d m = openvdb::Mat4d::identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m(c, r) = a.m[r][c];  // OpenVDB: row vectors
    m(3, r) = a.m[r][3];
  }
  return openvdb::math::Transform::createLinearTransform(m);
}

void write_grids(const std::string& path, openvdb::GridPtrVec grids) {
  openvdb::io::File(path).write(grids);
}

struct Agreement {
  int rays = 0, silhouette = 0, compared = 0, agree = 0, both = 0;
  std::vector<double> err;   // |hit − OpenVDB's hit| where both hit, in voxels (index space)
  double max_field = 0;      // the largest |φ| at our hits (OpenVDB's trilinear sampler), voxels
  double max_field_vdb = 0;  // the same at OpenVDB's hits

  double within(double bound) const {
    return static_cast<double>(
               std::count_if(err.begin(), err.end(), [&](double e) { return e <= bound; })) /
           static_cast<double>(err.size());
  }
};

// Random rays at the shape, through Boxwood (grid placed by `index_to_world`)
// and through OpenVDB's intersector in index space; distances in voxels.
Agreement compare(const std::string& accuracy, const Affine& index_to_world) {
  fs::path dir = temp_dir("agree");
  FloatGrid::Ptr grid = test_shape();
  FloatGrid::Ptr placed = grid->deepCopy();
  placed->setTransform(vdb_transform(index_to_world));
  std::string file = (dir / "shape.vdb").string();
  write_grids(file, {placed});
  std::string text = R"({"definitions": {"g": {"type": "vdb", "file": ")" + file +
                     R"(", "accuracy": ")" + accuracy + R"("}}, "root": [{"ref": "g"}]})";
  Scene s = load_scene_text(text, "test", dir.string());
  s.nodes = std::make_shared<WorkingSet>(s.nodes, WorkingSetOptions{});
  fs::remove_all(dir);

  // The intersector on the same tree, voxel size 1: its world is our index space.
  grid->setTransform(openvdb::math::Transform::createLinearTransform(1.0));
  openvdb::tools::LevelSetRayIntersector<FloatGrid> lsri(*grid);
  auto acc = grid->getConstAccessor();
  auto phi = [&](Vec3 p) {  // in voxels (the level set is in world units, voxel 0.05)
    float v = openvdb::tools::BoxSampler::sample(acc, openvdb::Vec3R(p.x, p.y, p.z));
    return std::fabs(static_cast<double>(v)) / 0.05;
  };
  auto vdb_hit = [&](Vec3 o, Vec3 d, Vec3* p) {
    openvdb::math::Ray<double> ray({o.x, o.y, o.z}, {d.x, d.y, d.z});
    openvdb::Vec3d xyz;
    if (!lsri.intersectsIS(ray, xyz)) return false;
    *p = {xyz.x(), xyz.y(), xyz.z()};
    return true;
  };
  Affine world_to_index = *index_to_world.inverse();
  TraceCounters counters;
  Tracer tracer(s, counters);
  test::Rng rng(5);
  Agreement a;
  const Vec3 centre{0, 0, 0};    // of the shape, in index space
  constexpr double kReach = 60;  // index units: the shape is ~40 voxels across
  for (a.rays = 0; a.rays < 3000; ++a.rays) {
    Vec3 oi = centre + rng.unit_vector() * kReach;
    Vec3 target = rng.in_box({-24, -24, -24}, {24, 24, 24});
    Vec3 di = normalize(target - oi);
    Vec3 pv;
    bool hv = vdb_hit(oi, di, &pv);
    // Within one voxel of the silhouette: a ray one voxel aside disagrees.
    Vec3 u = normalize(cross(di, std::fabs(di.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0}));
    Vec3 v = cross(di, u);
    bool near_edge = false;
    for (Vec3 off : {u, -u, v, -v}) {
      Vec3 dummy;
      if (vdb_hit(oi + off, di, &dummy) != hv) near_edge = true;
    }
    if (near_edge) {
      ++a.silhouette;
      continue;
    }
    Vec3 ow = index_to_world.point(oi), dw = index_to_world.vector(di);
    double scale = length(dw);
    Hit h = tracer.nearest(RayType::Primary, {ow, dw / scale}, 0, kInfinity, Footprint{});
    ++a.compared;
    if (h.found() != hv) continue;
    ++a.agree;
    if (!hv) continue;
    ++a.both;
    Vec3 pb = world_to_index.point(ow + dw / scale * h.t);
    a.err.push_back(length(pb - pv));
    a.max_field = std::max(a.max_field, phi(pb));
    a.max_field_vdb = std::max(a.max_field_vdb, phi(pv));
  }
  return a;
}

// Hit or miss agree on 99.9 % of the rays not within a voxel of the silhouette.
Agreement expect_agreement(const std::string& accuracy, const Affine& t) {
  Agreement a = compare(accuracy, t);
  EXPECT_GT(a.both, 1000);  // enough hits to say something
  EXPECT_LT(a.silhouette, a.rays / 5);
  EXPECT_GE(a.agree, 0.999 * a.compared) << a.agree << " of " << a.compared;
  std::printf(
      "%s: %d rays, %d near the silhouette, %d/%d agree; of %d hits %.2f %% within 1 voxel, "
      "%.2f %% within 2, %.2f %% within 0.1, worst %.3f; |phi| at hits <= %.2g voxel "
      "(OpenVDB's: %.2g)\n",
      accuracy.c_str(), a.rays, a.silhouette, a.agree, a.compared, a.both, 100 * a.within(1),
      100 * a.within(2), 100 * a.within(0.1), *std::max_element(a.err.begin(), a.err.end()),
      a.max_field, a.max_field_vdb);
  return a;
}

Affine uniform() {
  return Affine::scale({0.05, 0.05, 0.05});
}
Affine non_uniform() {
  return compose(Affine::translate({3, -1, 2}), Affine::scale({0.03, 0.07, 0.05}));
}
Affine general_affine() {
  Affine shear;
  shear.m[0][1] = 0.4;
  shear.m[1][2] = -0.25;
  return compose(Affine::translate({-2, 5, 1}),
                 compose(Affine::rotate(normalize(Vec3{1, 2, 3}), 37),
                         compose(shear, Affine::scale({0.04, 0.06, 0.05}))));
}

// A voxel box is hit in the middle of the ray's chord through it, taken only
// when the field changes sign along the chord: within half the chord (at most
// √3/2 voxel) of the surface.
TEST(VdbOpenvdb, BoxHitsAgreeWithLevelSetRayIntersector) {
  for (const Affine& t : {uniform(), non_uniform(), general_affine()}) {
    Agreement a = expect_agreement("box", t);
    EXPECT_GE(a.within(1.0), 0.999);
  }
}

// Refined hits are on OpenVDB's own trilinear zero set (its BoxSampler says
// |phi| ~ 0 there) and within 0.1 voxel of its intersector's hits, which find
// the zero by a secant step between samples and so stray a little themselves.
TEST(VdbOpenvdb, RefinedHitsAgreeWithinATenthOfAVoxel) {
  for (const Affine& t : {uniform(), non_uniform(), general_affine()}) {
    Agreement a = expect_agreement("refined", t);
    EXPECT_GE(a.within(0.1), 0.998);
    EXPECT_LT(a.max_field, 1e-3);
  }
}

// Against vdb_render (libopenvdb-tools) on the same file and camera: the
// pixels each covers agree on at least 98 % of the image. (The timed
// comparison at 1024×1024 is bench/run_vdb.sh.)
TEST(VdbOpenvdb, CoverageAgreesWithVdbRender) {
  fs::path dir = temp_dir("vdb_render");
  std::string vdb = (dir / "shape.vdb").string();
  write_grids(vdb, {test_shape()});
  std::string scene = (dir / "mask.json").string();
  std::ofstream(scene) << R"({"materials": {"white": {"diffuse": [1, 1, 1]}},
    "definitions": {"s": {"type": "vdb", "file": ")"
                       << vdb << R"(", "material": "white"}},
    "root": [{"ref": "s"}], "ambient": [1, 1, 1], "background": [0, 0, 0]})";
  const std::string size = "160x120", eye = "2.2,-3.4,1.7", look = "0.1,0,0.1";
  std::string bw = (dir / "bw.png").string(), vr = (dir / "vr.ppm").string();
  ASSERT_EQ(std::system((std::string(BOXWOOD_BIN) + " render " + scene + " -o " + bw + " --size " +
                         size + " --eye " + eye + " --look " + look + " --fov 40")
                            .c_str()),
            0);
  ASSERT_EQ(
      std::system(("vdb_render " + vdb + " " + vr + " -name surface -res " + size + " -translate " +
                   eye + " -lookat " + look + " -up 0,0,1 -fov 40 -shader matte -cpus 1")
                      .c_str()),
      0)
      << "vdb_render (libopenvdb-tools, tools/setup.sh) failed";
  // vdb_render's P6 file: magic, width, height, maxval, then RGB bytes.
  std::ifstream in(vr, std::ios::binary);
  std::string magic;
  int w = 0, h = 0, maxval = 0;
  in >> magic >> w >> h >> maxval;
  in.get();
  ASSERT_EQ(magic, "P6");
  std::vector<unsigned char> ppm(static_cast<size_t>(w) * h * 3);
  in.read(reinterpret_cast<char*>(ppm.data()), static_cast<std::streamsize>(ppm.size()));
  ASSERT_TRUE(in) << "short ppm";
  Image mine = read_image(bw);
  ASSERT_EQ(mine.width, w);
  ASSERT_EQ(mine.height, h);
  int agree = 0, covered = 0;
  for (int i = 0; i < w * h; ++i) {
    bool theirs = std::max({ppm[i * 3], ppm[i * 3 + 1], ppm[i * 3 + 2]}) > 8;
    bool ours = std::max({mine.rgb[i * 3], mine.rgb[i * 3 + 1], mine.rgb[i * 3 + 2]}) > 0.0025f;
    agree += theirs == ours;
    covered += ours;
  }
  fs::remove_all(dir);
  EXPECT_GT(covered, w * h / 10) << "the shape fills part of the frame";
  EXPECT_LT(covered, w * h * 9 / 10);
  EXPECT_GE(agree, 0.98 * w * h) << agree << " of " << w * h;
  std::printf("coverage agrees with vdb_render on %.2f %% of %d pixels (%.1f %% covered)\n",
              100.0 * agree / (w * h), w * h, 100.0 * covered / (w * h));
}

// Bad .vdb input through the real binary: non-zero exit, one line naming it.
class VdbCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = temp_dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& n) const { return (dir_ / n).string(); }

  std::string scene(const std::string& file, const std::string& grid) const {
    std::string p = path("scene.json");
    std::ofstream(p) << R"({"definitions": {"g": {"type": "vdb", "file": ")" << file
                     << R"(", "grid": ")" << grid << R"("}}, "root": [{"ref": "g"}]})";
    return p;
  }

  void expect_refused(const std::string& scene_file, const std::string& want) const {
    std::string cmd = "exec " + std::string(BOXWOOD_BIN) + " render " + scene_file + " -o " +
                      path("x.png") + " --size 16x16 >/dev/null 2>" + path("err") + " </dev/null";
    int status = std::system(cmd.c_str());
    std::ifstream in(path("err"));
    std::stringstream ss;
    ss << in.rdbuf();
    std::string err = ss.str();
    SCOPED_TRACE(want);
    ASSERT_TRUE(WIFEXITED(status)) << "killed by a signal";
    EXPECT_NE(WEXITSTATUS(status), 0);
    EXPECT_LT(WEXITSTATUS(status), 126);
    ASSERT_FALSE(err.empty());
    EXPECT_EQ(err.find('\n'), err.size() - 1) << "more than one line:\n" << err;
    EXPECT_NE(err.find(want), std::string::npos) << err;
  }

  fs::path dir_;
};

TEST_F(VdbCli, NotAVdbFile) {
  std::ofstream(path("fake.vdb")) << "this is not a grid\n";
  expect_refused(scene(path("fake.vdb"), "surface"), "fake.vdb: not a VDB file");
}

TEST_F(VdbCli, MissingGridListsTheNames) {
  FloatGrid::Ptr g = test_shape();
  auto other = FloatGrid::create(0.0f);
  other->setName("density");
  write_grids(path("two.vdb"), {g, other});
  expect_refused(scene(path("two.vdb"), "velocity"), "no grid named 'velocity' (the file has ");
  expect_refused(scene(path("two.vdb"), "velocity"), "'surface'");
  expect_refused(scene(path("two.vdb"), "velocity"), "'density'");
}

TEST_F(VdbCli, UnsupportedValueType) {
  openvdb::initialize();
  auto v = openvdb::Vec3SGrid::create();
  v->setName("vel");
  v->tree().setValue({1, 2, 3}, openvdb::Vec3s(1, 0, 0));
  write_grids(path("vel.vdb"), {v});
  expect_refused(scene(path("vel.vdb"), "vel"), "value type 'vec3s'");
}

// A float grid of class `c` with one voxel set, alone in `file`.
void write_one_voxel_grid(const std::string& file, const std::string& name, openvdb::GridClass c,
                          float background, float voxel) {
  openvdb::initialize();
  auto g = FloatGrid::create(background);
  g->setName(name);
  g->setGridClass(c);
  g->tree().setValue({0, 0, 0}, voxel);
  write_grids(file, {g});
}

TEST_F(VdbCli, FogGridAsLevelSet) {
  write_one_voxel_grid(path("fog.vdb"), "density", openvdb::GRID_FOG_VOLUME, 0.0f, 1.0f);
  expect_refused(scene(path("fog.vdb"), "density"), "is a fog volume, not a level set");
}

// Built into a store, builtin:vdb renders the same image as from memory, even
// with a cache budget far under its expanded leaves (which keeps evicting).
TEST_F(VdbCli, StoreRendersTheSameUnderATinyBudget) {
  std::string bin = BOXWOOD_BIN, db = path("v.db");
  ASSERT_EQ(std::system((bin + " build builtin:vdb -o " + db + " >/dev/null").c_str()), 0);
  std::string common = " --size 96x72 --threads 2 ";
  ASSERT_EQ(std::system((bin + " render builtin:vdb -o " + path("mem.png") + common).c_str()), 0);
  ASSERT_EQ(std::system((bin + " render " + db + " -o " + path("db.png") + common +
                         "--cache-mb 1.5 --stats " + path("stats.json"))
                            .c_str()),
            0);
  auto slurp = [](const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  EXPECT_FALSE(slurp(path("mem.png")).empty());
  EXPECT_EQ(slurp(path("db.png")), slurp(path("mem.png")));
  auto stats = nlohmann::json::parse(slurp(path("stats.json")));
  EXPECT_GT(stats["cache"]["evictions"].get<uint64_t>(), 0u);
  EXPECT_LT(stats["cache"]["budget_bytes"].get<uint64_t>(), 1600000u);
}

TEST_F(VdbCli, FrustumTransformIsRefused) {
  FloatGrid::Ptr g = test_shape();
  g->setTransform(openvdb::math::Transform::createFrustumTransform(
      openvdb::BBoxd({-50, -50, -50}, {50, 50, 50}), 0.5, 2.0, 0.05));
  write_grids(path("frustum.vdb"), {g});
  expect_refused(scene(path("frustum.vdb"), "surface"), "the grid's transform is not affine");
}

TEST_F(VdbCli, LevelSetWithoutLeaves) {
  openvdb::initialize();
  auto g = FloatGrid::create(0.15f);
  g->setName("surface");
  g->setGridClass(openvdb::GRID_LEVEL_SET);
  write_grids(path("empty.vdb"), {g});
  expect_refused(scene(path("empty.vdb"), "surface"), "has no leaves");
}

// Leaves are read only when a ray pierces them, so a level set whose leaves
// have no zero crossing is not refused up front: it renders as background
// (every pixel the same).
TEST_F(VdbCli, LevelSetWithoutZeroCrossingRendersEmpty) {
  write_one_voxel_grid(path("flat.vdb"), "surface", openvdb::GRID_LEVEL_SET, 0.15f, 0.1f);
  std::string png = path("flat.png");
  std::string cmd = std::string(BOXWOOD_BIN) + " render " + scene(path("flat.vdb"), "surface") +
                    " -o " + png + " --size 32x32 --eye 20,-30,15 --look 4,4,4 >/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  Image im = read_image(png);
  ASSERT_EQ(im.width, 32);
  for (size_t i = 0; i < im.rgb.size(); ++i)
    ASSERT_EQ(im.rgb[i], im.rgb[i % 3]) << "pixel " << i / 3;
}

TEST_F(VdbCli, MissingFile) {
  expect_refused(scene(path("nowhere.vdb"), "surface"), "nowhere.vdb: cannot open");
}

}  // namespace
}  // namespace boxwood

// Stores render exactly what their scenes render, at any budget: the image is
// bit-identical with 1 MB, 16 MB and an unlimited working set, for the city
// and for a store whose working set does not fit; the counters show the cache
// at work (a warm second render misses nothing; a tiny budget evicts).
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>

#include "core/render.h"
#include "frontend/source.h"
#include "scenes/vdb_import.h"
#include "store/node_store.h"
#include "tests/store_support.h"

namespace boxwood {
namespace {

constexpr uint64_t kMB = 1 << 20;

RenderResult render_view(const Scene& s, const std::string& view, int w = 96, int h = 72) {
  RenderSettings rs;
  rs.width = w;
  rs.height = h;
  rs.threads = 2;
  for (const View& v : s.views)
    if (v.name == view) return render(s, v, rs);
  ADD_FAILURE() << "no view " << view;
  return {};
}

// Stores built once for the suite: the shared city and a unique one whose
// nodes (13 MB in memory) do not fit the small budgets.
class StoreRender : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::fs::path(test::fs::temp_directory_path() /
                              ("boxwood_store_render_" + std::to_string(::getpid())));
    test::fs::create_directories(*dir_);
    test::build_builtin("city", city());
    test::build_builtin("city?unique=1&size=1", unique(), {8 << 10});
  }
  static void TearDownTestSuite() {
    test::fs::remove_all(*dir_);
    delete dir_;
  }
  static std::string city() { return (*dir_ / "city.db").string(); }
  static std::string unique() { return (*dir_ / "unique.db").string(); }

  static test::fs::path* dir_;
};

test::fs::path* StoreRender::dir_ = nullptr;

TEST_F(StoreRender, MetaHoldsTheWholeSceneDescription) {
  Scene mem = load_builtin("city");
  Scene st = open_store(city(), {.budget_bytes = 0});
  EXPECT_EQ(st.name, mem.name);
  ASSERT_EQ(st.materials.size(), mem.materials.size());
  for (size_t i = 0; i < st.materials.size(); ++i) {
    EXPECT_EQ(st.materials[i].name, mem.materials[i].name);
    EXPECT_EQ(std::memcmp(&st.materials[i].diffuse, &mem.materials[i].diffuse, sizeof(Color)), 0);
    EXPECT_EQ(st.materials[i].reflect, mem.materials[i].reflect);
  }
  ASSERT_EQ(st.lights.size(), mem.lights.size());
  EXPECT_EQ(std::memcmp(&st.lights[0].direction, &mem.lights[0].direction, sizeof(Vec3)), 0);
  ASSERT_EQ(st.views.size(), mem.views.size());
  for (size_t i = 0; i < st.views.size(); ++i) {
    EXPECT_EQ(st.views[i].name, mem.views[i].name);
    EXPECT_EQ(std::memcmp(&st.views[i].eye, &mem.views[i].eye, sizeof(Vec3)), 0);
    EXPECT_EQ(st.views[i].fov, mem.views[i].fov);
  }
  EXPECT_EQ(st.effects.shadows, mem.effects.shadows);
  EXPECT_EQ(st.effects.reflection, mem.effects.reflection);
  EXPECT_EQ(st.effects.max_depth, mem.effects.max_depth);
  EXPECT_EQ(std::memcmp(&st.background, &mem.background, sizeof(Color)), 0);
  EXPECT_EQ(std::memcmp(&st.ambient, &mem.ambient, sizeof(Color)), 0);
  EXPECT_EQ(std::memcmp(&st.root.to_child, &mem.root.to_child, sizeof(Affine)), 0);
  EXPECT_EQ(st.generation, 0u);
}

TEST_F(StoreRender, StreamedCountsMatchTheInMemoryCounts) {
  for (const char* spec : {"city", "city?unique=1&size=1"}) {
    Scene mem = load_builtin(spec);
    Scene st = open_store(std::string(spec) == "city" ? city() : unique(), {.budget_bytes = 0});
    EXPECT_EQ(st.counts.stored, mem.counts.stored) << spec;
    EXPECT_EQ(st.counts.terminal_stored, mem.counts.terminal_stored) << spec;
    EXPECT_EQ(st.counts.terminal_instanced, mem.counts.terminal_instanced) << spec;
    EXPECT_EQ(st.counts.edges, mem.counts.edges) << spec;
    EXPECT_EQ(st.counts.bytes, mem.counts.bytes) << spec;
    EXPECT_EQ(st.counts.depth, mem.counts.depth) << spec;
    EXPECT_EQ(st.counts.merged, mem.counts.merged) << spec;
  }
}

TEST_F(StoreRender, TheCityIsBitIdenticalAtEveryBudget) {
  Scene mem = load_builtin("city");
  for (const char* view : {"default", "street"}) {
    Image want = render_view(mem, view).image;
    for (uint64_t budget : {1 * kMB, 16 * kMB, uint64_t{0}}) {
      Scene st = open_store(city(), {.budget_bytes = budget});
      EXPECT_TRUE(test::same_pixels(render_view(st, view).image, want))
          << view << " with a budget of " << budget << " bytes";
    }
  }
}

TEST_F(StoreRender, AWorkingSetThatDoesNotFitStillRendersTheSameImage) {
  Scene mem = load_builtin("city?unique=1&size=1");
  Image want = render_view(mem, "overview").image;
  Scene whole = open_store(unique(), {.budget_bytes = 0});
  EXPECT_TRUE(test::same_pixels(render_view(whole, "overview").image, want));
  uint64_t working_set = whole.nodes->cache_counters().peak_bytes;
  ASSERT_GT(working_set, 4 * kMB) << "the view should need more than the budgets below";
  for (uint64_t budget : {1 * kMB, 256 * uint64_t{1024}}) {
    Scene st = open_store(unique(), {.budget_bytes = budget});
    EXPECT_TRUE(test::same_pixels(render_view(st, "overview").image, want)) << budget;
    CacheCounters c = st.nodes->cache_counters();
    EXPECT_GT(c.evictions, 0u) << budget;
    EXPECT_LT(c.peak_bytes, working_set) << budget;
  }
}

TEST_F(StoreRender, ASecondRenderWithABudgetThatHoldsItMissesNothing) {
  Scene st = open_store(unique(), {.budget_bytes = 64 * kMB});
  render_view(st, "default");
  CacheCounters first = st.nodes->cache_counters();
  ASSERT_GT(first.misses, 0u);
  ASSERT_LT(first.peak_bytes, 64 * kMB);
  render_view(st, "default");
  CacheCounters second = st.nodes->cache_counters();
  EXPECT_EQ(second.misses, first.misses);
  EXPECT_EQ(second.store_reads, first.store_reads);
  EXPECT_GT(second.hits, first.hits);
  EXPECT_EQ(second.evictions, 0u);
}

TEST_F(StoreRender, FarBelowTheWorkingSetItCompletesEvictingAndSaysSo) {
  Scene st = open_store(unique(), {.budget_bytes = 32 * 1024});
  Image first = render_view(st, "default").image;
  CacheCounters a = st.nodes->cache_counters();
  Image second = render_view(st, "default").image;
  CacheCounters b = st.nodes->cache_counters();
  EXPECT_TRUE(test::same_pixels(first, second));
  EXPECT_GT(a.evictions, 0u);
  EXPECT_GT(b.misses, a.misses) << "a thrashing cache misses again on the second render";
  EXPECT_GT(b.store_bytes, a.store_bytes);
  EXPECT_EQ(b.budget_bytes, 32u * 1024u);
}

TEST_F(StoreRender, OnlyPiercedClustersAreRead) {
  Scene st = open_store(unique(), {.budget_bytes = 0});
  NodeStore meta(unique(), {});
  render_view(st, "street", 32, 24);
  CacheCounters c = st.nodes->cache_counters();
  EXPECT_GT(c.store_reads, 0u);
  EXPECT_LT(c.store_reads, meta.layout().clusters / 2)
      << "a street-level view should touch a small part of the store";
}

}  // namespace
}  // namespace boxwood

namespace boxwood {
namespace {

// Every kind of terminal and deferred node survives a store: each built-in
// scene (fog bricks and voxel cell arrays included) and each sample scene
// renders from its store exactly as from memory.
TEST(StoreRoundTrip, EveryBuiltInAndSampleSceneRendersFromItsStoreBitForBit) {
  test::TempDir dir;
  std::vector<std::string> sources = {"builtin:city", "builtin:teapot", "builtin:vdb",
                                      "builtin:vdb?coarse=1&refined=1", "builtin:vdb?fog=1"};
  for (const auto& f : test::fs::directory_iterator(BOXWOOD_SOURCE_DIR "/scenes"))
    if (f.path().extension() == ".json") sources.push_back(f.path().string());
  for (const std::string& src : sources) {
    Scene mem = open_source(src, {});
    std::string db = dir.path("s.db");
    build_store(db, [&](GraphSink& sink) { return load_scene_source(src, &sink); });
    Scene st = open_source(db, {});
    RenderSettings rs;
    rs.width = 64;
    rs.height = 48;
    rs.threads = 2;
    Image want = render(mem, mem.views.at(0), rs).image;
    EXPECT_TRUE(test::same_pixels(render(st, st.views.at(0), rs).image, want)) << src;
  }
}

// Every kind of VDB node a grid read from a file becomes — a level set's
// blocks hit at the voxel box or refined, a fog's blocks of leaves and tiles —
// renders from a store (which holds the blocks themselves, made at build)
// exactly as from the file (whose blocks are read only when a ray pierces
// them), lit and shadowed; the store needs the file no more.
TEST(StoreRoundTrip, EveryVdbKindFromAFileRendersFromItsStoreBitForBit) {
  test::TempDir dir;
  std::string ls = dir.path("shape.vdb"), fog = dir.path("fog.vdb");
  write_builtin_vdb(ls, 0.04, false);
  write_builtin_vdb(fog, 0.04, true, 1 /* zip */);
  struct Kind {
    const char* name;
    std::string definition;
  };
  std::vector<Kind> kinds = {
      {"box", R"("file": ")" + ls + R"(", "accuracy": "box", "material": "clay")"},
      {"refined", R"("file": ")" + ls + R"(", "accuracy": "refined", "material": "clay")"},
      {"fog", R"("file": ")" + fog + R"(", "fog": true, "material": "smoke")"}};
  for (const Kind& k : kinds) {
    SCOPED_TRACE(k.name);
    std::string scene = dir.path(std::string(k.name) + ".json");
    std::ofstream(scene) << R"({"materials": {"clay": {"diffuse": [0.8, 0.5, 0.3]},
        "smoke": {"scatter": 1.5, "absorb": 0.5}, "floor": {}},
      "definitions": {"g": {"type": "vdb", )"
                         << k.definition << R"(},
        "floor": {"type": "rect", "size": [8, 8], "material": "floor"}},
      "root": [{"ref": "g"}, {"ref": "floor", "transform": [{"translate": [0, 0, -1.6]}]}],
      "lights": [{"position": [-4, -6, 7]}], "effects": {"shadows": true},
      "views": {"v": {"eye": [3.2, -5.2, 2.6], "look": [0, 0, 0], "fov": 40}}})";
    Scene mem = open_source(scene, {});
    std::string db = dir.path(std::string(k.name) + ".db");
    build_store(db, [&](GraphSink& sink) { return load_scene_source(scene, &sink); });
    Scene st = open_source(db, {});
    RenderSettings rs;
    rs.width = 64;
    rs.height = 48;
    rs.threads = 2;
    RenderResult want = render(mem, mem.views.at(0), rs);
    EXPECT_GT(mem.nodes->cache_counters().expansions, 0u) << "the file's blocks are read lazily";
    EXPECT_TRUE(test::same_pixels(render(st, st.views.at(0), rs).image, want.image));
    EXPECT_EQ(st.nodes->cache_counters().expansions, 0u) << "the store holds the blocks";
  }
}

}  // namespace
}  // namespace boxwood

// The real `boxwood` binary: bad input of every kind gives a non-zero exit
// and one clear line on stderr, never a crash; good renders write images that
// read back; `info` and `render --stats` report what docs/CLI.md promises.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "imageio/image_io.h"
#include "tests/command_run.h"

namespace boxwood {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

// A private folder for one test's files.
class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("boxwood_cli_" + std::to_string(::getpid()) + "_" + info->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name)) << text;
    return path(name);
  }

  static std::string slurp(const std::string& p) { return test::slurp(p); }

  using Run = test::CliRun;
  Run run(const std::string& args) const { return test::run_boxwood(args, dir_.string()); }

  // A bad command: non-zero exit (not a signal, not a shell's 126/127) and
  // exactly one non-empty line on stderr containing `want`.
  void expect_refused(const std::string& args, const std::string& want) const {
    Run r = run(args);
    SCOPED_TRACE("boxwood " + args);
    EXPECT_TRUE(r.exited) << "killed by a signal";
    EXPECT_NE(r.code, 0);
    EXPECT_LT(r.code, 126);
    ASSERT_FALSE(r.err.empty());
    EXPECT_EQ(r.err.back(), '\n');
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "more than one line:\n" << r.err;
    EXPECT_THAT(r.err, HasSubstr(want));
  }

  // The stats JSON of a 64x48 render of the city with extra `flags`.
  nlohmann::json city_stats(const std::string& flags) const {
    std::string stats = path("stats.json");
    Run r = run("render builtin:city -o " + path("c.png") + " --size 64x48 --stats " + stats + " " +
                flags);
    EXPECT_EQ(r.code, 0) << r.err;
    return nlohmann::json::parse(slurp(stats), nullptr, /*allow_exceptions=*/false);
  }

  // The node counts `info --json` reports for `source`.
  nlohmann::json info_nodes(const std::string& source) const {
    Run r = run("info '" + source + "' --json");
    EXPECT_EQ(r.code, 0) << r.err;
    return nlohmann::json::parse(r.out, nullptr, /*allow_exceptions=*/false)["nodes"];
  }

  std::string scene_file() const {
    return write("scene.json", R"({
      "definitions": {"b": {"type": "box", "size": [1, 1, 1]}},
      "root": [{"ref": "b"}],
      "lights": [{"position": [3, -4, 5]}],
      "views": {"front": {"eye": [2, -3, 1.5], "look": [0, 0, 0]}}
    })");
  }

  fs::path dir_;
};

TEST_F(Cli, MissingSceneFile) {
  expect_refused("render /nonexistent/scene.json -o " + path("x.png"), "/nonexistent/scene.json");
}

TEST_F(Cli, MalformedJsonNamesLineAndColumn) {
  std::string f = write("bad.json", "{\n  \"root\": [\n    {\"type\": \"box\",, }\n  ]\n}\n");
  expect_refused("render " + f + " -o " + path("x.png"), "bad.json:3:");
}

TEST_F(Cli, UnknownDefinitionTypeOrReference) {
  std::string t = write("t.json", R"({"root": [{"type": "teacup"}]})");
  expect_refused("render " + t + " -o " + path("x.png"), "'teacup'");
  std::string r = write("r.json", R"({"root": [{"ref": "nothing"}]})");
  expect_refused("render " + r + " -o " + path("x.png"), "'nothing'");
  expect_refused("info " + r, "'nothing'");
}

TEST_F(Cli, BadRenderFlags) {
  // Each flag, and what its one line must name.
  const std::pair<const char*, const char*> cases[] = {
      {"--size 0x0", "--size"}, {"--size 64", "--size"},       {"--spp 0", "--spp"},
      {"--spp lots", "--spp"},  {"--fov 0", "--fov"},          {"--fov 180", "--fov"},
      {"--fov -5", "--fov"},    {"--view nowhere", "nowhere"}, {"--tiles 3/2", "--tiles"},
      {"--tiles 1", "--tiles"}, {"--tiles -1/4", "--tiles"},   {"--eye 1,2", "--eye"},
  };
  std::string cmd = "render " + scene_file() + " -o " + path("x.png") + " ";
  for (const auto& [flags, want] : cases) expect_refused(cmd + flags, want);
}

TEST_F(Cli, UnwritableOrUnsupportedOutput) {
  std::string s = scene_file();
  expect_refused("render " + s + " -o /nonexistent/dir/x.png", "/nonexistent/dir/x.png");
  expect_refused("render " + s + " -o " + path("x.bmp"), "x.bmp");
  EXPECT_FALSE(fs::exists("/nonexistent/dir/x.png"));
}

TEST_F(Cli, UnknownBuiltinOrCommand) {
  expect_refused("render builtin:moon -o " + path("x.png"), "moon");
  expect_refused("info 'builtin:city?size=99'", "size");
  expect_refused("paint builtin:city", "subcommand");
}

TEST_F(Cli, GoodRendersReadBackWithTheRightSize) {
  std::string s = scene_file();
  for (const char* ext : {"png", "jpg", "exr", "tif"}) {
    std::string out = path(std::string("img.") + ext);
    Run r = run("render " + s + " -o " + out + " --size 40x30 --threads 2");
    ASSERT_EQ(r.code, 0) << r.err;
    Image img = read_image(out);
    EXPECT_EQ(img.width, 40) << ext;
    EXPECT_EQ(img.height, 30) << ext;
    float peak = 0;
    for (float v : img.rgb) peak = std::max(peak, v);
    EXPECT_GT(peak, 0.05f) << ext << ": the box is visible";
  }
}

// OpenImageIO is a module loaded for the formats that need it: a PNG render
// never maps its libraries (half a second of dynamic linking), an EXR does.
TEST_F(Cli, OnlyFormatsOtherThanPngLoadOpenImageIo) {
  std::string s = scene_file();
  auto loads_oiio = [&](const std::string& ext) {
    std::string cmd = "LD_DEBUG=files exec " + std::string(BOXWOOD_BIN) + " render " + s + " -o " +
                      path("o." + ext) + " --size 8x8 >/dev/null 2>" + path("ld") + " </dev/null";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << ext;
    std::string log = slurp(path("ld"));
    EXPECT_THAT(log, HasSubstr("libboxwood_frontend")) << "LD_DEBUG shows the libraries loaded";
    return log.find("libOpenImageIO") != std::string::npos;
  };
  EXPECT_FALSE(loads_oiio("png"));
  EXPECT_TRUE(loads_oiio("exr"));
}

TEST_F(Cli, InfoReportsThePapersCityCounts) {
  nlohmann::json n = info_nodes("builtin:city");
  EXPECT_GE(n.value("terminal_instanced", 0ull), 38000u);
  EXPECT_LT(n.value("terminal_stored", ~0ull), 600u);
  n = info_nodes("builtin:city?size=8");
  EXPECT_GE(n.value("terminal_instanced", 0ull), 1000000000u);
  EXPECT_LT(n.value("terminal_stored", ~0ull), 600u);
}

TEST_F(Cli, RenderStatsHaveTheDesignKeys) {
  nlohmann::json j = city_stats("");
  ASSERT_TRUE(j.is_object());
  EXPECT_TRUE(j["time_s"].is_number());
  for (const char* k : {"primary", "shadow", "reflection", "refraction"})
    EXPECT_TRUE(j["rays"][k].is_number_unsigned()) << k;
  EXPECT_EQ(j["rays"]["primary"].get<uint64_t>(), 64u * 48u);
  EXPECT_GT(j["box_tests"].get<uint64_t>(), 0u);
  EXPECT_GT(j["nodes_visited"].get<uint64_t>(), 0u);
  for (const char* k : {"hits", "misses", "evictions", "store_reads", "store_bytes", "expansions",
                        "resident_bytes", "peak_bytes", "budget_bytes"})
    EXPECT_TRUE(j["cache"][k].is_number_unsigned()) << k;
  for (const char* k : {"stored", "terminal_stored", "terminal_instanced"})
    EXPECT_TRUE(j["nodes"][k].is_number_unsigned()) << k;
  EXPECT_GE(j["nodes"]["terminal_instanced"].get<uint64_t>(), 38000u);
}

TEST_F(Cli, RenderStatsReportResolutionClipping) {
  nlohmann::json j = city_stats("--lod 2");
  ASSERT_TRUE(j.is_object());
  EXPECT_GT(j["clipped"].get<uint64_t>(), 0u);
  EXPECT_EQ(j["image"]["lod_px"].get<double>(), 2.0);
}

}  // namespace
}  // namespace boxwood

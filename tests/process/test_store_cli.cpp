// The CLI on stores: `build` then `render`/`info` give the same images and
// counts as the scene itself; every kind of broken store is one clear error
// line and a non-zero exit, never a crash; a build killed at any moment leaves
// the old store or nothing at the destination.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

#include "imageio/image_io.h"
#include "store/format.h"
#include "store/node_store.h"
#include "store/sqlite_db.h"
#include "tests/store_support.h"
#include "tests/support.h"

namespace boxwood {
namespace {

using ::testing::HasSubstr;

void expect_one_line_error(const test::CliRun& r, const std::string& phrase) {
  EXPECT_TRUE(r.exited) << "killed by a signal: " << r.err;
  EXPECT_NE(r.code, 0);
  EXPECT_THAT(r.err, HasSubstr(phrase));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

TEST(StoreCli, BuildThenRenderAndInfoMatchTheBuiltin) {
  test::TempDir d;
  test::CliRun b = test::run_boxwood({"build", "builtin:city", "-o", d.path("city.db")}, d);
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_THAT(b.out, HasSubstr("wrote"));
  for (const std::string& src : {std::string("builtin:city"), d.path("city.db")}) {
    std::string tag = src == "builtin:city" ? "mem" : "store";
    test::CliRun r = test::run_boxwood({"render", src, "-o", d.path(tag + ".exr"), "--size",
                                        "80x60", "--view", "street", "--cache-mb", "1"},
                                       d);
    ASSERT_EQ(r.code, 0) << r.err;
    test::CliRun i = test::run_boxwood({"info", src, "--json"}, d);
    ASSERT_EQ(i.code, 0) << i.err;
    std::ofstream(d.path(tag + ".json")) << i.out;
  }
  EXPECT_TRUE(test::same_pixels(read_image(d.path("mem.exr")), read_image(d.path("store.exr"))));
  EXPECT_EQ(nlohmann::json::parse(test::slurp(d.path("mem.json"))),
            nlohmann::json::parse(test::slurp(d.path("store.json"))));
}

TEST(StoreCli, BuildsASceneFile) {
  test::TempDir d;
  std::ofstream(d.path("scene.json")) << R"({
    "materials": {"red": {"diffuse": [0.8, 0.1, 0.1], "specular": 0.3}},
    "definitions": {"b": {"type": "box", "size": [1, 2, 3], "material": "red"}},
    "root": [{"ref": "b"}, {"ref": "b", "transform": [{"rotate": {"axis": [0, 0, 1], "degrees": 30}},
                                                      {"translate": [3, 0, 0]}]}],
    "lights": [{"type": "point", "position": [5, -5, 8]}],
    "effects": ["shadows"]
  })";
  ASSERT_EQ(test::run_boxwood({"build", d.path("scene.json"), "-o", d.path("s.db")}, d).code, 0);
  for (const std::string& src : {d.path("scene.json"), d.path("s.db")})
    ASSERT_EQ(test::run_boxwood({"render", src, "-o", src + ".exr", "--size", "40x30"}, d).code, 0);
  EXPECT_TRUE(
      test::same_pixels(read_image(d.path("scene.json.exr")), read_image(d.path("s.db.exr"))));
  expect_one_line_error(test::run_boxwood({"build", d.path("s.db"), "-o", d.path("t.db")}, d),
                        "is a store already");
  expect_one_line_error(test::run_boxwood({"build", "builtin:nope", "-o", d.path("t.db")}, d),
                        "no such built-in scene");
  std::ofstream(d.path("bad.json")) << R"({"root": [{"ref": "missing"}]})";
  expect_one_line_error(test::run_boxwood({"build", d.path("bad.json"), "-o", d.path("t.db")}, d),
                        "unknown definition");
  expect_one_line_error(test::run_boxwood({"build", "builtin:city", "-o", "/nonexistent/t.db"}, d),
                        "cannot create a temporary file");
  // A failed build leaves nothing behind: no store, no temporary file.
  for (const auto& e : test::fs::directory_iterator(d.dir()))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
  EXPECT_FALSE(test::fs::exists(d.path("t.db")));
}

// Broken copies of a good store, each made the way damage happens.
class BrokenStore : public ::testing::Test {
 protected:
  void SetUp() override {
    good_ = d_.path("good.db");
    test::build_builtin("city", good_);
  }
  std::string copy(const std::string& name) {
    test::fs::copy_file(good_, d_.path(name));
    return d_.path(name);
  }
  void sql(const std::string& path, const std::string& statement) {
    Database db(path, OpenMode::Create);
    db.exec(statement);
  }
  uint64_t root_cluster() { return cluster_of(NodeStore(good_, {}).scene().root.child); }
  test::CliRun render(const std::string& store) {
    return test::run_boxwood({"render", store, "-o", d_.path("out.png"), "--size", "24x16"}, d_);
  }

  test::TempDir d_;
  std::string good_;
};

TEST_F(BrokenStore, TheGoodOneRenders) {
  EXPECT_EQ(render(good_).code, 0) << render(good_).err;
}

TEST_F(BrokenStore, Truncated) {
  std::string bytes = test::slurp(good_);
  for (size_t keep : {bytes.size() / 2, bytes.size() - 1000, size_t{50}}) {
    std::ofstream(d_.path("cut.db"), std::ios::binary) << bytes.substr(0, keep);
    expect_one_line_error(render(d_.path("cut.db")),
                          keep < 100 ? "not an SQLite file" : "truncated");
    expect_one_line_error(test::run_boxwood({"info", d_.path("cut.db")}, d_), "cut.db");
  }
}

TEST_F(BrokenStore, FlippedBytesInANodeRecord) {
  // Find the root cluster's record bytes in the file and flip one of them, as
  // a bad disk would.
  std::string blob;
  {
    Database db(good_, OpenMode::Immutable);
    Statement s(db, "SELECT data FROM clusters WHERE id = ?");
    s.bind(1, static_cast<int64_t>(root_cluster()));
    ASSERT_TRUE(s.step());
    blob = std::string(s.column_blob(0));
  }
  std::string bytes = test::slurp(good_);
  size_t at = bytes.find(blob.substr(0, 200));
  ASSERT_NE(at, std::string::npos);
  bytes[at + 60] = static_cast<char>(bytes[at + 60] ^ 0x10);
  std::ofstream(d_.path("flip.db"), std::ios::binary) << bytes;
  expect_one_line_error(render(d_.path("flip.db")), "checksum");
}

TEST_F(BrokenStore, AnotherFormatVersion) {
  std::string v1 = copy("v1.db");  // before terminal records had normal planes
  sql(v1, "UPDATE meta SET value = '1' WHERE key = 'format_version'");
  expect_one_line_error(render(v1), "format version 1");
  expect_one_line_error(test::run_boxwood({"info", v1}, d_), "format version 1");
  std::string v3 = copy("v3.db");  // before face arrays
  sql(v3, "UPDATE meta SET value = '3' WHERE key = 'format_version'");
  expect_one_line_error(render(v3), "format version 3, but this build reads version 6");
  std::string v5 = copy("v5.db");  // before faces in single precision
  sql(v5, "UPDATE meta SET value = '5' WHERE key = 'format_version'");
  expect_one_line_error(render(v5), "format version 5, but this build reads version 6");
}

TEST_F(BrokenStore, NotSqliteAtAll) {
  std::ofstream(d_.path("text.db")) << "this is not a database, just some words\n";
  expect_one_line_error(render(d_.path("text.db")), "not an SQLite file");
  std::string other = d_.path("other.db");
  sql(other, "CREATE TABLE t(x)");  // SQLite, but not a store
  expect_one_line_error(render(other), "not a Boxwood store");
  expect_one_line_error(render(d_.path("absent.db")), "cannot open the store");
}

TEST_F(BrokenStore, AReferencedNodeIsMissing) {
  std::string gone = copy("gone.db");
  sql(gone, "DELETE FROM clusters WHERE id <> " + std::to_string(root_cluster()));
  expect_one_line_error(render(gone), "is missing");
}

TEST_F(BrokenStore, DamagedMeta) {
  std::string m = copy("meta.db");
  sql(m, "UPDATE meta SET value = '[1, 2' WHERE key = 'views'");
  expect_one_line_error(render(m), "meta.views");
  std::string r = copy("root.db");
  sql(r, "UPDATE meta SET value = X'00112233' WHERE key = 'root'");
  expect_one_line_error(render(r), "meta.root");
}

// Kills `boxwood build` at spread-out moments of its run; after each, the
// destination must hold what it held before (or nothing), unless the build got
// to finish, when it must hold the complete new store, byte for byte.
void kill_builds(const test::TempDir& d, const std::string& dest, bool had_old) {
  // Long enough (about 0.5 s) that kills spread over it land while it writes,
  // now that the binary starts in 0.07 s.
  const std::string spec = "builtin:city?unique=1&size=2";
  std::string old = had_old ? test::slurp(dest) : "";
  auto timed = [&](const std::vector<std::string>& args) {
    auto start = std::chrono::steady_clock::now();
    EXPECT_EQ(test::run_boxwood(args, d).code, 0);
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  // Kills aim at the build itself, past the binary's start-up.
  double startup = timed({"--version"});
  double took = timed({"build", spec, "-o", d.path("full.db")});
  const std::string complete = test::slurp(d.path("full.db"));  // builds are deterministic
  test::Rng rng(had_old ? 1 : 2);
  int finished = 0, killed_while_writing = 0;
  const int runs = 8;
  // A killed build leaves its temporary file beside the destination; the
  // next build removes it (its process is gone), so at most one is there.
  auto temporaries = [&] {
    int n = 0;
    for (const auto& e : test::fs::directory_iterator(d.dir()))
      n += e.path().filename().string().rfind(".dest.db.tmp-", 0) == 0;
    return n;
  };
  for (int k = 0; k < runs; ++k) {
    pid_t pid = test::spawn_boxwood({"build", spec, "-o", dest}, d, "kill");
    // Spread over the build and a little past it.
    double at = startup + (took - startup) * (k + rng.uniform(0, 1)) / (runs - 2);
    std::this_thread::sleep_for(std::chrono::duration<double>(at));
    ::kill(pid, SIGKILL);
    test::CliRun r = test::wait_boxwood(pid, d, "kill");
    int left = temporaries();
    EXPECT_LE(left, 1) << "a build removes the temporaries killed builds left";
    if (r.exited) {
      ASSERT_EQ(r.code, 0) << r.err;
      ++finished;
      EXPECT_EQ(left, 0);
      EXPECT_EQ(test::slurp(dest), complete);
      // Put the old state back for the next round.
      if (had_old)
        std::ofstream(dest, std::ios::binary) << old;
      else
        test::fs::remove(dest);
      continue;
    }
    killed_while_writing += left;
    // Killed between the rename and the exit, a build has finished all the same.
    bool replaced = test::fs::exists(dest) && (!had_old || test::slurp(dest) != old);
    if (replaced) {
      EXPECT_EQ(test::slurp(dest), complete) << "killed after " << at << " s";
      ++finished;
      if (had_old)
        std::ofstream(dest, std::ios::binary) << old;
      else
        test::fs::remove(dest);
    }
  }
  EXPECT_GT(killed_while_writing, 0) << "no kill came while writing: the test proves nothing";
  // A build that completes leaves no temporary behind, its own or another's.
  test::CliRun last = test::run_boxwood({"build", spec, "-o", dest}, d);
  ASSERT_EQ(last.code, 0) << last.err;
  EXPECT_EQ(temporaries(), 0);
  if (had_old) std::ofstream(dest, std::ios::binary) << old;
  EXPECT_LT(finished, runs);
}

TEST(StoreCli, AKilledBuildLeavesNothingAtTheDestination) {
  test::TempDir d;
  kill_builds(d, d.path("dest.db"), false);
}

TEST(StoreCli, AKilledBuildLeavesTheOldStore) {
  test::TempDir d;
  test::build_builtin("city", d.path("dest.db"));
  kill_builds(d, d.path("dest.db"), true);
  EXPECT_EQ(NodeStore(d.path("dest.db"), {}).scene().counts.stored,
            load_builtin("city").counts.stored);
}

}  // namespace
}  // namespace boxwood

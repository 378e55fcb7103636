// Offline renders that assemble: `render --tiles I/N` writes only shard I's
// tiles (OUTPUT.shard-I-of-N, whole or not at all), `merge` joins them into
// the very bytes one render writes, a finished shard is not rendered again
// (but a damaged one or one of another job is), and an image is rendered and
// written a band of rows at a time, never held whole.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

#include "imageio/image_io.h"
#include "imageio/shard_file.h"
#include "tests/command_run.h"
#include "tests/sanitizer_allowance.h"

extern char** environ;

namespace boxwood {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

class RenderShards : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("boxwood_shards_" + std::to_string(::getpid()) + "_" + info->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  test::CliRun run(const std::string& args) const { return test::run_boxwood(args, dir_.string()); }
  void ok(const std::string& args) const {
    test::CliRun r = run(args);
    ASSERT_EQ(r.code, 0) << "boxwood " << args << ": " << r.err;
  }
  // The names in the folder other than the captured output.
  std::vector<std::string> files() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_)) {
      std::string n = e.path().filename().string();
      if (n != "stdout" && n != "stderr") out.push_back(n);
    }
    std::sort(out.begin(), out.end());
    return out;
  }
  fs::path dir_;
};

// 200x150 is 7x5 tiles; the band budget of 0.1 MB is 32 rows of 200 pixels,
// so every shard is written in five bands.
const char* kCity = "render builtin:city --size 200x150 ";

TEST_F(RenderShards, ShardsHoldOnlyTheirTilesAndMergeToTheBytesOfOneRender) {
  for (const char* ext : {"exr", "png"}) {
    std::string full = path(std::string("full.") + ext), out = path(std::string("city.") + ext);
    ok(kCity + std::string("-o ") + full);
    uint64_t job = 0;
    for (int i = 0; i < 3; ++i) {
      ok(kCity + std::string("-o ") + out + " --tiles " + std::to_string(i) + "/3 --band-mb 0.1");
      std::string shard = shard_path(out, i, 3);
      ShardHeader h = read_shard_header(shard);
      EXPECT_EQ(h.width, 200);
      EXPECT_EQ(h.height, 150);
      EXPECT_EQ(h.index, i);
      EXPECT_EQ(h.count, 3);
      if (i > 0) {
        EXPECT_EQ(h.job, job) << "one job";
      }
      job = h.job;
      EXPECT_EQ(shard_state(shard, h), ShardState::Complete);
      // Its own tiles only: 35 tiles, 12 for shard 0, 12 and 11; each record
      // names its tile.
      std::string bytes = test::slurp(shard);
      uint32_t count;
      std::memcpy(&count, bytes.data() + bytes.size() - 8, 4);
      EXPECT_EQ(count, i == 2 ? 11u : 12u);
      size_t at = bytes.find('\n') + 1;
      for (uint32_t k = 0; k < count; ++k) {
        uint32_t head[2];
        std::memcpy(head, bytes.data() + at, 8);
        EXPECT_EQ(head[0], static_cast<uint32_t>(i) + 3 * k);
        at += 8 + head[1];
      }
      EXPECT_EQ(at + 12, bytes.size());
    }
    EXPECT_FALSE(fs::exists(out)) << "a shard writes no image";
    ok("merge " + out + " --shards 3");
    EXPECT_EQ(test::slurp(out), test::slurp(full)) << ext << ": the merge is one render's file";
    EXPECT_EQ(read_image(out).rgb, read_image(full).rgb) << ext;
  }
}

TEST_F(RenderShards, BandsMakeTheSameFileAsOneBand) {
  for (const std::string flags : {"", " --window 400,300,100,50", " --spp 3"}) {
    ok(kCity + std::string("-o ") + path("one.png") + flags);
    ok(kCity + std::string("-o ") + path("bands.png") + flags + " --band-mb 0.1");
    EXPECT_EQ(test::slurp(path("one.png")), test::slurp(path("bands.png"))) << flags;
  }
  ok(kCity + std::string("-o ") + path("one.exr"));
  ok(kCity + std::string("-o ") + path("bands.exr") + " --band-mb 0.01");  // one tile row a band
  EXPECT_EQ(test::slurp(path("one.exr")), test::slurp(path("bands.exr")));
}

TEST_F(RenderShards, OnlyMissingDamagedOrForeignShardsAreRenderedAgain) {
  std::string out = path("c.png"), shard = shard_path(out, 1, 3);
  std::string cmd = kCity + std::string("-o ") + out + " --tiles 1/3";
  ok(cmd);
  auto first = fs::last_write_time(shard);
  test::CliRun again = run(cmd);
  EXPECT_EQ(again.code, 0);
  EXPECT_THAT(again.err, HasSubstr("is complete; not rendering it again"));
  EXPECT_EQ(fs::last_write_time(shard), first) << "not written again";
  // Cut short (a copy that stopped halfway): rendered again, whole.
  fs::resize_file(shard, fs::file_size(shard) / 2);
  test::CliRun cut = run(cmd);
  EXPECT_EQ(cut.code, 0);
  EXPECT_THAT(cut.err, HasSubstr("incomplete"));
  ShardHeader h = read_shard_header(shard);
  EXPECT_EQ(shard_state(shard, h), ShardState::Complete);
  // Another render into the same name is another job.
  test::CliRun other = run(cmd + " --spp 2");
  EXPECT_EQ(other.code, 0);
  EXPECT_THAT(other.err, HasSubstr("another render"));
  EXPECT_NE(read_shard_header(shard).job, h.job);
  // A merge names what is missing, and refuses shards of two jobs.
  ok(kCity + std::string("-o ") + out + " --tiles 0/3");
  test::CliRun merge = run("merge " + out + " --shards 3");
  EXPECT_NE(merge.code, 0);
  EXPECT_THAT(merge.err, HasSubstr("not complete"));
  EXPECT_THAT(merge.err, HasSubstr("2 missing"));
  EXPECT_EQ(merge.err.find('\n'), merge.err.size() - 1) << merge.err;
  ok(kCity + std::string("-o ") + out + " --tiles 2/3");
  merge = run("merge " + out + " --shards 3");
  EXPECT_NE(merge.code, 0);
  EXPECT_THAT(merge.err, HasSubstr("another render"));
  EXPECT_FALSE(fs::exists(out));
  // A damaged tile in a shard that looks complete: the merge says so and
  // leaves no image.
  ok(cmd);
  std::string bytes = test::slurp(shard);
  bytes[bytes.find('\n') + 20] ^= 0x5a;
  std::ofstream(shard, std::ios::binary) << bytes;
  merge = run("merge " + out + " --shards 3");
  EXPECT_NE(merge.code, 0);
  EXPECT_THAT(merge.err, HasSubstr("damaged"));
  EXPECT_FALSE(fs::exists(out));
  EXPECT_THAT(files(), ::testing::Each(::testing::Not(HasSubstr(".tmp-"))));
}

// A shard killed while it renders leaves no shard (only its temporary, which
// the next writer of that shard removes), and the re-run completes it.
TEST_F(RenderShards, AKilledShardLeavesNothingAndIsRenderedByTheRerun) {
  std::string out = path("k.exr");
  std::vector<std::string> args = {BOXWOOD_BIN, "render",   "builtin:city", "-o",  out,
                                   "--size",    "1024x768", "--tiles",      "0/2", "--threads",
                                   "1"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, BOXWOOD_BIN, nullptr, nullptr, argv.data(), environ), 0);
  bool writing = false;
  for (int i = 0; i < 3000 && !writing; ++i) {
    for (const std::string& f : files()) writing = writing || f.find(".tmp-") != std::string::npos;
    if (!writing) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(writing) << "the shard's temporary never appeared";
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the shard finished before it was killed";
  EXPECT_FALSE(fs::exists(shard_path(out, 0, 2)));
  ok("render builtin:city -o " + out + " --size 1024x768 --tiles 0/2");
  EXPECT_TRUE(fs::exists(shard_path(out, 0, 2)));
  EXPECT_EQ(files(), std::vector<std::string>{"k.exr.shard-0-of-2"}) << "the orphan was removed";
}

// The peak memory of `boxwood args`, in MB, as GNU time reports it (from
// the kernel's accounting of that process alone), or -1 if it failed. Under
// ASan a small quarantine, so freed bands are not all still held.
double peak_mb(const std::string& args, const std::string& scratch) {
  std::string report = scratch + "/peak";
  std::string cmd = "ASAN_OPTIONS=\"$ASAN_OPTIONS:quarantine_size_mb=16\" /usr/bin/time -f %M -o " +
                    report + " " + BOXWOOD_BIN + " " + args + " >/dev/null 2>&1";
  if (std::system(cmd.c_str()) != 0) return -1;
  return std::stod("0" + test::slurp(report)) / 1024;
}

// 4096x2048 is 128 MB of pixels (colour and coverage) held whole; in bands
// of 8 MB the render stays far below that, and its file is the same.
TEST_F(RenderShards, AnImageLargerThanItsBandIsNeverHeldWhole) {
  std::string scene = path("box.json");
  std::ofstream(scene) << R"({"definitions": {"b": {"type": "box", "size": [1, 1, 1]}},
    "root": [{"ref": "b"}], "lights": [{"position": [3, -4, 5]}],
    "views": {"front": {"eye": [2, -3, 1.5], "look": [0, 0, 0]}}})";
  std::string common = "render " + scene + " --size 4096x2048 --threads 2 -o ";
  double whole = peak_mb(common + path("whole.png") + " --band-mb 1024", dir_.string());
  double banded = peak_mb(common + path("banded.png") + " --band-mb 8", dir_.string());
  ASSERT_GT(whole, 0);
  ASSERT_GT(banded, 0);
  EXPECT_GT(whole, 128) << "held whole, the image is all there at once";
  EXPECT_LT(banded, 90 + test::kSanitizerAllowanceKb / 1024.0)
      << "one band and the encoder, not the image";
  EXPECT_LT(banded + 100, whole) << "the bands hold less than the image";
  EXPECT_EQ(test::slurp(path("whole.png")), test::slurp(path("banded.png")));
}

TEST_F(RenderShards, BadSplitsAreRefused) {
  for (const auto& [flags, want] : std::vector<std::pair<std::string, std::string>>{
           {"--tiles 1/2 --order scattered", "scattered"}, {"--band-mb 0", "--band-mb"}}) {
    test::CliRun r = run(kCity + std::string("-o ") + path("x.png ") + flags);
    EXPECT_NE(r.code, 0) << flags;
    EXPECT_THAT(r.err, HasSubstr(want)) << flags;
  }
  for (const std::string& args :
       {"merge " + path("x.png") + " --shards 0", "merge " + path("x.bmp") + " --shards 2",
        "merge " + path("none.png") + " --shards 2"}) {
    test::CliRun r = run(args);
    EXPECT_NE(r.code, 0) << args;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << args << ": " << r.err;
  }
}

}  // namespace
}  // namespace boxwood

// Helpers for the store and working-set tests: a private folder, the CLI run
// as a child process (so a test can also kill it), and a store built from a
// built-in scene in-process.
#pragma once
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/image.h"
#include "scenes/builtin.h"
#include "store/build_store.h"

namespace boxwood::test {

namespace fs = std::filesystem;

// A folder of its own for one test, removed with everything in it afterwards.
class TempDir {
 public:
  TempDir() {
    const auto* t = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("boxwood_store_" + std::to_string(::getpid()) + "_" +
                                        t->test_suite_name() + "_" + t->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  ~TempDir() { fs::remove_all(dir_); }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  const fs::path& dir() const { return dir_; }

 private:
  fs::path dir_;
};

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Starts the boxwood binary with `args`; its stdout and stderr go to files in
// `dir` (named after `tag`).
inline pid_t spawn_boxwood(const std::vector<std::string>& args, const TempDir& dir,
                           const std::string& tag) {
  std::string out = dir.path(tag + ".out"), err = dir.path(tag + ".err");
  pid_t pid = ::fork();
  if (pid == 0) {
    int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    int in = ::open("/dev/null", O_RDONLY);
    ::dup2(o, 1);
    ::dup2(e, 2);
    ::dup2(in, 0);
    std::vector<char*> argv;
    std::string bin = BOXWOOD_BIN;
    argv.push_back(bin.data());
    std::vector<std::string> copy = args;
    for (std::string& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(bin.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

struct CliRun {
  bool exited = false;  // false: ended by a signal (a crash, unless the test killed it)
  int code = -1;
  std::string out, err;
};

inline CliRun wait_boxwood(pid_t pid, const TempDir& dir, const std::string& tag) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  CliRun r;
  r.exited = WIFEXITED(status);
  r.code = r.exited ? WEXITSTATUS(status) : -1;
  r.out = slurp(dir.path(tag + ".out"));
  r.err = slurp(dir.path(tag + ".err"));
  return r;
}

inline CliRun run_boxwood(const std::vector<std::string>& args, const TempDir& dir) {
  return wait_boxwood(spawn_boxwood(args, dir, "run"), dir, "run");
}

// A store of builtin:`spec`, built in-process as `boxwood build` does.
inline BuildResult build_builtin(const std::string& spec, const std::string& path,
                                 StoreWriteOptions o = {}) {
  return build_store(
      path, [&](GraphSink& sink) { return load_builtin(spec, &sink); }, o);
}

// Bit for bit, not merely equal as floats.
inline bool same_pixels(const Image& a, const Image& b) {
  return a.width == b.width && a.height == b.height && a.rgb.size() == b.rgb.size() &&
         std::memcmp(a.rgb.data(), b.rgb.data(), a.rgb.size() * sizeof(float)) == 0;
}

}  // namespace boxwood::test

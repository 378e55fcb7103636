// The real `boxwood` binary run as a shell command, for the tests that start
// it: its exit status and what it wrote.
#pragma once
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace boxwood::test {

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct CommandRun {
  bool exited = false;  // false: killed by a signal
  int code = -1;
  std::string out, err;
};

// Runs the binary with `args` (shell words), its stdout and stderr captured
// through files in the folder `scratch`.
inline CommandRun run_boxwood(const std::string& args, const std::string& scratch) {
  std::string out = scratch + "/stdout", err = scratch + "/stderr";
  std::string cmd =
      "exec " + std::string(BOXWOOD_BIN) + " " + args + " >" + out + " 2>" + err + " </dev/null";
  int status = std::system(cmd.c_str());
  CommandRun r;
  r.exited = WIFEXITED(status);
  r.code = r.exited ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

}  // namespace boxwood::test

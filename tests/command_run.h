// The real `boxwood` binary run as a shell command line, for the tests that
// start it: its exit status and what it wrote (tests/store_support.h runs it
// from an argument list).
#pragma once
#include <cstdlib>
#include <string>

#include "tests/store_support.h"

namespace boxwood::test {

// Runs the binary with `args` (shell words), its stdout and stderr captured
// through files in the folder `scratch`.
inline CliRun run_boxwood(const std::string& args, const std::string& scratch) {
  std::string out = scratch + "/stdout", err = scratch + "/stderr";
  std::string cmd =
      "exec " + std::string(BOXWOOD_BIN) + " " + args + " >" + out + " 2>" + err + " </dev/null";
  int status = std::system(cmd.c_str());
  CliRun r;
  r.exited = WIFEXITED(status);
  r.code = r.exited ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

}  // namespace boxwood::test

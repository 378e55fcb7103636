// `boxwood bench` through the real binary on tiny inputs: the reports' CSV
// columns, and bad flags refused with one line.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

namespace boxwood {

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs the CLI; returns its exit status, with stdout and stderr in *out.
int run_cli(const std::string& args, std::string* out) {
  std::string cmd = std::string(BOXWOOD_BIN) + " " + args + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  char buf[4096];
  size_t n;
  out->clear();
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out->append(buf, n);
  int status = ::pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "boxwood_bench_cli_" + std::to_string(::getpid()) + "_" + name;
}

}  // namespace

TEST(BenchCli, ToleranceLadderAndCoherenceReport) {
  std::string out, path = temp_path("tol.csv");
  ASSERT_EQ(run_cli("bench tol builtin:teapot --size 24x18 --tol-list 4,1 --reference-tol 0.5 "
                    "--repeats 1 --csv " +
                        path,
                    &out),
            0)
      << out;
  std::string text = slurp(path);
  EXPECT_EQ(text.rfind("tol,time_s,time_ratio,rmse,differing_pct,silhouette_pct,mrays_s\n4,", 0),
            0u)
      << text;
  EXPECT_NE(text.find("\n0.5,"), std::string::npos) << text;

  ASSERT_EQ(run_cli("bench coherence builtin:teapot --size 24x18 --repeats 1 --csv " + path, &out),
            0)
      << out;
  text = slurp(path);
  EXPECT_EQ(text.rfind("kept,time_s,time_ratio,expansions,expansion_ratio,subdivision_s,"
                       "subdivision_pct,other_pct\n1,",
                       0),
            0u)
      << text;
  EXPECT_NE(text.find("\n0,"), std::string::npos) << text;
  std::remove(path.c_str());
}

TEST(BenchCli, WritesCsvAndRejectsBadInput) {
  std::string out, path = temp_path("cli.csv");
  ASSERT_EQ(run_cli("bench spp builtin:city --size 16x12 --spp-list 1,2 --reference-spp 4 "
                    "--repeats 1 --csv " +
                        path,
                    &out),
            0)
      << out;
  std::string text = slurp(path);
  EXPECT_EQ(text.rfind("spp,time_s,time_ratio,rmse,differing_pct,silhouette_pct,mrays_s\n1,", 0),
            0u)
      << text;
  EXPECT_NE(text.find("\n4,"), std::string::npos) << text;
  std::remove(path.c_str());

  for (const char* bad :
       {"bench spp builtin:city --spp-list 1,x", "bench spp builtin:city --spp-list 0",
        "bench lod builtin:city --lod-list 1,-2",
        "bench throughput builtin:city --threads-list 1.5",
        "bench spp builtin:city --csv /nonexistent-folder/x.csv",
        "bench lod builtin:city --plot out.jpg", "bench spp builtin:city --view nowhere --size 8x8",
        "bench throughput builtin:city --repeats 0", "bench tol builtin:teapot --tol-list 1,0",
        "bench tol builtin:teapot --reference-tol -1",
        "bench coherence builtin:teapot --plot out.png",
        "bench coherence builtin:teapot --tol 0"}) {
    EXPECT_NE(run_cli(bad, &out), 0) << bad;
    EXPECT_NE(out.find("error"), std::string::npos) << bad << ": " << out;
    EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << bad << ": " << out;
  }
}

}  // namespace boxwood

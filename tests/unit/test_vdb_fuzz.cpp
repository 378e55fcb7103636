// Damaged .vdb files: mutants of real ones (bits flipped, words overwritten
// with sizes that lie, stretches zeroed or copied, the file cut short) are
// each read as a scene reads them — the grid names, the grid and its
// transform, the mirror of its tree, every block expanded from its leaves —
// in a child process with a memory limit, watched for progress. Each must end
// in a grid read whole or a refusal with a one-line message: never a signal,
// an abort, another kind of exception (std::bad_alloc: an allocation the file
// asked for), an allocation past the limit or a hang.
//
// The suite runs BOXWOOD_VDB_FUZZ_MUTANTS mutants (10,000 by default); a
// longer run: BOXWOOD_VDB_FUZZ_MUTANTS=200000 build/bin/boxwood_unit_tests
// --gtest_filter='VdbFuzz.*'; one mutant again: BOXWOOD_VDB_FUZZ_FIRST=N
// BOXWOOD_VDB_FUZZ_MUTANTS=1 (a failing one is also written to a file).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

#include "core/expander.h"
#include "core/vdb_block.h"
#include "scenes/vdb_file.h"
#include "scenes/vdb_import.h"
#include "tests/store_support.h"

namespace boxwood {
namespace {

// What the child tells the parent, in memory they share.
struct Progress {
  std::atomic<uint64_t> next{0};  // the mutant being read
  std::atomic<uint64_t> refused{0}, accepted{0}, failed{0};
  char first_failure[512] = {};
  char sample_refusal[512] = {};
};

size_t env_or(const char* name, size_t fallback) {
  const char* v = std::getenv(name);
  return v ? static_cast<size_t>(std::strtoull(v, nullptr, 10)) : fallback;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Mutant `i` of one of the seeds: one to three damages, chosen by i alone.
std::string mutate(const std::vector<std::string>& seeds, uint64_t i) {
  std::mt19937_64 rng(0x9E3779B97F4A7C15ull * (i + 1));
  std::string m = seeds[i % seeds.size()];
  auto pick = [&](uint64_t n) { return n == 0 ? 0 : static_cast<size_t>(rng() % n); };
  int damages = 1 + static_cast<int>(rng() % 3);
  for (int d = 0; d < damages && !m.empty(); ++d) {
    // Half the damages fall in the first 4 KB: the header, the metadata,
    // the transform and the topology, where sizes and counts live.
    size_t span = (rng() & 1) ? std::min<size_t>(m.size(), 4096) : m.size();
    switch (rng() % 6) {
      case 0:  // flip bits
        for (int k = 1 + static_cast<int>(rng() % 4); k > 0; --k)
          m[pick(span)] ^= static_cast<char>(1 << (rng() % 8));
        break;
      case 1: {  // a 4-byte word that lies: a size or count of another magnitude
        const uint32_t lies[] = {0,
                                 1,
                                 0x7FFFFFFF,
                                 0xFFFFFFFF,
                                 0x80000000,
                                 0x00010000,
                                 static_cast<uint32_t>(m.size()),
                                 static_cast<uint32_t>(m.size() + 1),
                                 static_cast<uint32_t>(rng())};
        uint32_t v = lies[rng() % std::size(lies)];
        size_t at = pick(span) & ~size_t{3};
        if (at + 4 <= m.size()) std::memcpy(&m[at], &v, 4);
        break;
      }
      case 2: {  // an 8-byte word that lies
        const uint64_t lies[] = {0,
                                 ~uint64_t{0},
                                 uint64_t{1} << 40,
                                 0x7FFFFFFFFFFFFFFFull,
                                 m.size(),
                                 static_cast<uint64_t>(rng())};
        uint64_t v = lies[rng() % std::size(lies)];
        size_t at = pick(span);
        if (at + 8 <= m.size()) std::memcpy(&m[at], &v, 8);
        break;
      }
      case 3:  // cut short
        m.resize(pick(m.size()));
        break;
      case 4: {  // zeroed header fields or buffers
        size_t at = pick(span), len = 1 + pick(256);
        std::memset(&m[at], 0, std::min(len, m.size() - at));
        break;
      }
      default: {  // a stretch copied from elsewhere
        size_t from = pick(m.size()), to = pick(span), len = 1 + pick(64);
        len = std::min({len, m.size() - from, m.size() - to});
        std::memmove(&m[to], &m[from], len);
        break;
      }
    }
  }
  return m;
}

// Reads a mutant as a scene would: every grid, its mirror, every block.
void read_whole(std::string bytes) {
  auto src = VdbBytes::in_memory(std::move(bytes), "mutant.vdb");
  for (const std::string& name : vdb_grid_names(*src)) {
    auto grid = VdbGrid::read(src, name);
    grid->index_to_world();
    bool fog = grid->grid_class() == VdbGridClass::FogVolume;
    std::vector<Material> materials(1);
    materials[0].extinction = fog ? 1 : 0;
    MemoryGraph graph;
    GraphBuilder builder(graph, materials);
    VdbDefinition def;
    def.grid = name;
    def.fog = fog;
    def.accuracy = VdbAccuracy::Refined;
    add_vdb_bytes(builder, def, src);
    auto expand = [](const Node& n) {
      if (n.kind == NodeKind::Deferred && n.expander == kExpanderVdb)
        expander(n.expander).expand(n);
    };
    for (NodeId id = graph.first_id(); id < graph.end_id(); ++id) {
      expand(graph.at(id));
      for (const Node& child : graph.at(id).inline_children) expand(child);
    }
  }
}

void one_line(const char* what, char* out, size_t cap) {
  std::snprintf(out, cap, "%s", what);
}

[[noreturn]] void fuzz_child(const std::vector<std::string>& seeds, uint64_t first, size_t count,
                             Progress* p) {
#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
  // Sanitizers reserve terabytes of address space; elsewhere a 2 GB limit
  // turns an allocation the file asked for into std::bad_alloc (a failure).
  rlimit limit{2ull << 30, 2ull << 30};
  setrlimit(RLIMIT_AS, &limit);
#endif
  char failure[512];
  for (uint64_t i = first; i < first + count; ++i) {
    p->next.store(i);
    std::string m = mutate(seeds, i);
    try {
      read_whole(std::move(m));
      p->accepted.fetch_add(1);
      continue;
    } catch (const VdbFileError& e) {
      std::string what = e.what();
      bool ok = !what.empty() && what.find('\n') == std::string::npos;
      if (ok) {
        if (p->refused.fetch_add(1) == 0) one_line(e.what(), p->sample_refusal, 512);
        continue;
      }
      std::snprintf(failure, sizeof failure, "mutant %llu: a refusal of %zu characters over lines",
                    static_cast<unsigned long long>(i), what.size());
    } catch (const std::invalid_argument& e) {  // add_vdb's and a block's refusals
      if (std::strchr(e.what(), '\n') == nullptr && e.what()[0] != 0) {
        p->refused.fetch_add(1);
        continue;
      }
      std::snprintf(failure, sizeof failure, "mutant %llu: a bad message",
                    static_cast<unsigned long long>(i));
    } catch (const std::runtime_error& e) {  // an expansion's refusals
      if (std::strchr(e.what(), '\n') == nullptr && e.what()[0] != 0) {
        p->refused.fetch_add(1);
        continue;
      }
      std::snprintf(failure, sizeof failure, "mutant %llu: a bad message",
                    static_cast<unsigned long long>(i));
    } catch (const std::bad_alloc&) {
      std::snprintf(failure, sizeof failure, "mutant %llu: std::bad_alloc",
                    static_cast<unsigned long long>(i));
    } catch (const std::exception& e) {
      std::snprintf(failure, sizeof failure, "mutant %llu: an unexpected exception: %s",
                    static_cast<unsigned long long>(i), e.what());
    }
    if (p->failed.fetch_add(1) == 0) one_line(failure, p->first_failure, sizeof p->first_failure);
  }
  p->next.store(first + count);
  std::_Exit(0);
}

TEST(VdbFuzz, MutatedFilesAreReadOrRefusedNeverCrash) {
  test::TempDir dir;
  // Seeds: a level set and a fog volume, with each of OpenVDB's compressions
  // (none, zip, blosc; active-mask on the last two), small enough to read
  // thousands of times.
  std::vector<std::string> seeds;
  const int compressions[] = {0, 0x1 | 0x2, 0x4 | 0x2};
  for (bool fog : {false, true})
    for (int c : compressions) {
      std::string path = dir.path("seed" + std::to_string(seeds.size()) + ".vdb");
      write_builtin_vdb(path, 0.15, fog, c);
      seeds.push_back(slurp(path));
      ASSERT_GT(seeds.back().size(), 200u);
      ASSERT_NO_THROW(read_whole(seeds.back())) << "seed " << seeds.size() - 1 << " reads";
    }
  size_t count = env_or("BOXWOOD_VDB_FUZZ_MUTANTS", 10000);
  uint64_t first = env_or("BOXWOOD_VDB_FUZZ_FIRST", 0);  // to run one again
  auto* p = static_cast<Progress*>(
      mmap(nullptr, sizeof(Progress), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0));
  ASSERT_NE(p, MAP_FAILED);
  new (p) Progress;
  p->next.store(first);
  pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) fuzz_child(seeds, first, count, p);
  // A mutant that takes more than this is a hang.
  constexpr auto kStall = std::chrono::seconds(20);
  uint64_t seen = ~uint64_t{0};
  auto since = std::chrono::steady_clock::now();
  int status = 0;
  bool hung = false;
  for (;;) {
    pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    uint64_t now = p->next.load();
    if (now != seen) {
      seen = now, since = std::chrono::steady_clock::now();
    } else if (std::chrono::steady_clock::now() - since > kStall) {
      hung = true;
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  uint64_t at = p->next.load();
  if (hung || !WIFEXITED(status)) {
    // The mutant, kept for a look: boxwood render a scene that names it.
    std::string keep = (std::filesystem::temp_directory_path() /
                        ("vdb_fuzz_mutant_" + std::to_string(at) + ".vdb"))
                           .string();
    std::ofstream(keep, std::ios::binary) << mutate(seeds, at);
    std::printf("mutant %llu written to %s\n", static_cast<unsigned long long>(at), keep.c_str());
  }
  EXPECT_FALSE(hung) << "mutant " << at << " hangs";
  ASSERT_TRUE(WIFEXITED(status)) << "mutant " << at << " ends the process with signal "
                                 << (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_EQ(at, first + count);
  EXPECT_EQ(p->failed.load(), 0u) << p->first_failure;
  EXPECT_EQ(p->refused.load() + p->accepted.load(), count);
  // Most damage is noticed; what is not (a flipped bit in a leaf's value, a
  // metadata string) still makes a grid that reads whole.
  EXPECT_GT(p->refused.load(), count / 4);
  std::printf("%zu mutants: %llu refused (e.g. \"%s\"), %llu read whole\n", count,
              static_cast<unsigned long long>(p->refused.load()), p->sample_refusal,
              static_cast<unsigned long long>(p->accepted.load()));
  munmap(p, sizeof(Progress));
}

}  // namespace
}  // namespace boxwood

// The working set's access trace and what is computed from it: the trace is
// the same for any thread count; Mattson's one-pass LRU curve gives, at every
// budget, the misses the working set itself counts (one thread); MIN never
// misses more than LRU and equals it where the budget holds everything;
// Denning's W(t, τ) equals a brute-force count; the file round-trips and a
// damaged one is refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <list>
#include <map>
#include <set>

#include "bench/report/cache_analysis.h"
#include "core/render.h"
#include "store/access_trace_file.h"
#include "store/node_store.h"
#include "store/store_error.h"
#include "tests/store_support.h"
#include "tests/support.h"

namespace boxwood {
namespace {

constexpr uint64_t kMB = 1 << 20;

// A store whose working set is many blocks: the unique city of one district.
class AccessTraceStore : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::fs::path(test::fs::temp_directory_path() /
                              ("boxwood_access_trace_" + std::to_string(::getpid())));
    test::fs::create_directories(*dir_);
    test::build_builtin("city?unique=1&size=1", store());
  }
  static void TearDownTestSuite() {
    test::fs::remove_all(*dir_);
    delete dir_;
  }
  static std::string store() { return (*dir_ / "unique.db").string(); }

  // One render of the store's default view; `trace` records it when given.
  static CacheCounters render_store(uint64_t budget, int threads, AccessTrace* trace = nullptr,
                                    bool scattered = false) {
    Scene s = open_store(store(), {.budget_bytes = budget});
    RenderSettings rs;
    rs.width = 96;
    rs.height = 72;
    rs.threads = threads;
    rs.trace = trace;
    rs.scattered = scattered;
    render(s, s.views.at(0), rs);
    return s.nodes->cache_counters();
  }

  static test::fs::path* dir_;
};

test::fs::path* AccessTraceStore::dir_ = nullptr;

TEST_F(AccessTraceStore, TheTraceIsTheSameWhateverTheThreadCount) {
  for (bool scattered : {false, true}) {
    AccessTrace one, two, eight;
    render_store(0, 1, &one, scattered);
    render_store(0, 2, &two, scattered);
    render_store(2 * kMB, 8, &eight, scattered);  // and whatever the budget
    std::string a = encode_access_trace({96 * 72, one.accesses()});
    ASSERT_GT(one.accesses().size(), 1000u);
    EXPECT_EQ(encode_access_trace({96 * 72, two.accesses()}), a) << scattered;
    EXPECT_EQ(encode_access_trace({96 * 72, eight.accesses()}), a) << scattered;
  }
}

TEST_F(AccessTraceStore, TheOnePassLruCurveIsTheWorkingSetsOwnMissCount) {
  AccessTrace trace;
  CacheCounters whole = render_store(0, 1, &trace);
  std::vector<BlockAccess> a = trace.accesses();
  EXPECT_EQ(access_count(a), whole.hits + whole.misses);
  std::vector<uint64_t> d = lru_stack_distances(a);
  EXPECT_EQ(lru_misses(d, distinct_bytes(a)), whole.misses) << "cold misses only";
  // Budgets from a tenth of the view's blocks up: above what one ray pins (the
  // blocks of its path, which the working set never evicts), LRU exactly.
  uint64_t all = distinct_bytes(a);
  int evicting = 0;
  for (double f : {0.12, 0.2, 0.35, 0.5, 0.7, 0.9}) {
    auto budget = static_cast<uint64_t>(f * static_cast<double>(all));
    CacheCounters c = render_store(budget, 1);
    EXPECT_EQ(lru_misses(d, budget), c.misses) << f << " of the view's blocks";
    evicting += c.evictions > 0;
  }
  EXPECT_GE(evicting, 5) << "the budgets should make the cache evict";
}

// A byte-budgeted LRU cache simulated the plain way: a list, evicting from
// its cold end until the rest fit, the block just used always kept.
uint64_t simulated_lru_misses(const std::vector<BlockAccess>& trace, uint64_t budget) {
  std::list<std::pair<uint64_t, uint64_t>> lru;  // (block, bytes), most recent first
  uint64_t used = 0, misses = 0;
  for (const BlockAccess& a : trace) {
    auto it = std::find_if(lru.begin(), lru.end(), [&](auto& e) { return e.first == a.block; });
    if (it != lru.end()) {
      lru.splice(lru.begin(), lru, it);
      continue;
    }
    ++misses;
    lru.emplace_front(a.block, a.bytes);
    used += a.bytes;
    while (used > budget && lru.size() > 1) {
      used -= lru.back().second;
      lru.pop_back();
    }
  }
  return misses;
}

std::vector<BlockAccess> random_trace(uint64_t seed, int n, int blocks, uint64_t pixels) {
  test::Rng r(seed);
  std::vector<uint64_t> bytes(static_cast<size_t>(blocks));
  for (auto& b : bytes) b = static_cast<uint64_t>(r.integer(1, 100));
  std::vector<BlockAccess> out;
  uint64_t t = 0;
  for (int i = 0; i < n; ++i) {
    if (r.chance(0.3) && t + 1 < pixels) ++t;
    // Skewed: low ids often, so that reuse distances spread.
    auto b = static_cast<uint64_t>(std::min(r.integer(0, blocks - 1), r.integer(0, blocks - 1)));
    if (!out.empty() && out.back().time == t && out.back().block == b) {
      ++out.back().repeats;
      continue;
    }
    out.push_back({t, b, bytes[b], BlockKind::Stored, 1});
  }
  return out;
}

TEST(CacheAnalysis, StackDistancesGiveTheMissesOfASimulatedLruAtEveryBudget) {
  for (uint64_t seed : {1, 2, 3}) {
    std::vector<BlockAccess> t = random_trace(seed, 3000, 60, 500);
    std::vector<uint64_t> d = lru_stack_distances(t);
    for (uint64_t budget = 100; budget <= distinct_bytes(t) + 100; budget += 137)
      EXPECT_EQ(lru_misses(d, budget), simulated_lru_misses(t, budget)) << seed << " " << budget;
  }
}

TEST(CacheAnalysis, MinNeverMissesMoreThanLruAndEqualsItWhenEverythingFits) {
  for (uint64_t seed : {4, 5, 6}) {
    std::vector<BlockAccess> t = random_trace(seed, 3000, 60, 500);
    std::vector<uint64_t> d = lru_stack_distances(t);
    uint64_t all = distinct_bytes(t);
    for (uint64_t budget = 100; budget < all; budget += 151)
      EXPECT_LE(min_misses(t, budget), lru_misses(d, budget)) << seed << " " << budget;
    std::set<uint64_t> blocks;
    for (const BlockAccess& a : t) blocks.insert(a.block);
    EXPECT_EQ(min_misses(t, all), lru_misses(d, all));
    EXPECT_EQ(min_misses(t, all), blocks.size()) << "only the cold misses";
  }
}

TEST(CacheAnalysis, DenningsWorkingSetEqualsABruteForceCount) {
  const uint64_t pixels = 300;
  std::vector<BlockAccess> t = random_trace(7, 2000, 40, pixels);
  for (uint64_t tau : {1, 2, 7, 50, 400}) {
    std::vector<uint64_t> w = working_set_bytes(t, pixels, tau);
    ASSERT_EQ(w.size(), pixels);
    for (uint64_t now = 0; now < pixels; ++now) {
      std::map<uint64_t, uint64_t> in_window;  // block → bytes, used in (now − τ, now]
      for (const BlockAccess& a : t)
        if (a.time <= now && a.time + tau > now) in_window[a.block] = a.bytes;
      uint64_t want = 0;
      for (const auto& [b, bytes] : in_window) want += bytes;
      ASSERT_EQ(w[now], want) << "t " << now << ", τ " << tau;
    }
  }
}

TEST(AccessTraceFile, RoundTripsAndRefusesDamage) {
  AccessTraceFile f{500, random_trace(8, 2000, 30, 500)};
  f.accesses[3].kind = BlockKind::Expansion;
  f.accesses[3].block = f.accesses[2].block;  // the same id in the other kind is another block
  std::string bytes = encode_access_trace(f);
  AccessTraceFile g = decode_access_trace(bytes, "t");
  ASSERT_EQ(g.pixels, f.pixels);
  ASSERT_EQ(g.accesses.size(), f.accesses.size());
  for (size_t i = 0; i < f.accesses.size(); ++i) {
    EXPECT_EQ(g.accesses[i].time, f.accesses[i].time);
    EXPECT_EQ(g.accesses[i].block, f.accesses[i].block);
    EXPECT_EQ(g.accesses[i].bytes, f.accesses[i].bytes);
    EXPECT_EQ(g.accesses[i].kind, f.accesses[i].kind);
    EXPECT_EQ(g.accesses[i].repeats, f.accesses[i].repeats);
  }
  EXPECT_LT(bytes.size(), f.accesses.size() * 4) << "a few bytes a record";
  for (size_t at : {size_t{0}, size_t{9}, bytes.size() / 2, bytes.size() - 1}) {
    std::string bad = bytes;
    bad[at] = static_cast<char>(bad[at] ^ 0x10);
    EXPECT_THROW(decode_access_trace(bad, "t"), StoreError) << at;
  }
  EXPECT_THROW(decode_access_trace(bytes.substr(0, bytes.size() - 7), "t"), StoreError);
  EXPECT_THROW(decode_access_trace("", "t"), StoreError);
}

}  // namespace
}  // namespace boxwood

// The working set's cache behaviour against an independent model of LRU with
// the same byte budget, pinning, failing loads, expansions and pass-through.
#include <gtest/gtest.h>

#include <list>
#include <map>

#include "core/expander.h"
#include "store/store_error.h"
#include "store/working_set.h"
#include "tests/fake_loader.h"
#include "tests/support.h"

namespace boxwood {
namespace {

using test::FakeLoader;

uint64_t bytes_of(uint64_t block) {
  return test::fake_block_bytes(block);
}

// The textbook LRU over blocks with sizes: a hit moves a block to the front; a
// miss inserts it there, then the least recent others go while over budget.
struct LruModel {
  explicit LruModel(uint64_t b) : budget(b) {}
  uint64_t budget;
  std::list<uint64_t> order;  // most recent first
  std::map<uint64_t, uint64_t> size;
  uint64_t total = 0, hits = 0, misses = 0, evictions = 0;

  void access(uint64_t block) {
    if (size.count(block)) {
      ++hits;
      order.remove(block);
      order.push_front(block);
      return;
    }
    ++misses;
    order.push_front(block);
    size[block] = bytes_of(block);
    total += size[block];
    while (budget > 0 && total > budget && order.size() > 1) {
      uint64_t victim = order.back();
      order.pop_back();
      total -= size[victim];
      size.erase(victim);
      ++evictions;
    }
  }
};

std::vector<uint64_t> scripted_blocks(uint64_t seed, int n) {
  // A skewed mix: a hot set, a cold tail and scans, so that hits, misses and
  // evictions all happen.
  test::Rng r(seed);
  std::vector<uint64_t> seq;
  for (int i = 0; i < n; ++i) {
    double u = r.uniform(0, 1);
    if (u < 0.6)
      seq.push_back(static_cast<uint64_t>(r.integer(1, 8)));
    else if (u < 0.9)
      seq.push_back(static_cast<uint64_t>(r.integer(1, 60)));
    else
      for (int k = 0; k < 5; ++k) seq.push_back(static_cast<uint64_t>(20 + k));
  }
  return seq;
}

class LruAgainstModel : public ::testing::TestWithParam<std::tuple<int, double>> {};

TEST_P(LruAgainstModel, CountsMatchTheModel) {
  auto [stripes, fraction] = GetParam();
  uint64_t all = 0;
  for (uint64_t b = 1; b <= 60; ++b) all += bytes_of(b);
  uint64_t budget = static_cast<uint64_t>(fraction * static_cast<double>(all));
  auto loader = std::make_shared<FakeLoader>();
  WorkingSet ws(loader, {.budget_bytes = budget, .stripes = stripes});
  LruModel model(budget);
  test::Rng slots(5);
  for (uint64_t b : scripted_blocks(17, 4000)) {
    uint32_t slot =
        static_cast<uint32_t>(slots.integer(0, static_cast<int>(FakeLoader::nodes_in(b) - 1)));
    NodePtr n = ws.get(FakeLoader::id(b, slot));
    ASSERT_EQ(n->material, FakeLoader::material(b, slot));
    model.access(b);
  }
  CacheCounters c = ws.cache_counters();
  EXPECT_EQ(c.hits, model.hits);
  EXPECT_EQ(c.misses, model.misses);
  EXPECT_EQ(c.evictions, model.evictions);
  EXPECT_EQ(c.resident_bytes, model.total);
  EXPECT_EQ(c.store_reads, model.misses);
  EXPECT_EQ(c.budget_bytes, budget);
  EXPECT_EQ(static_cast<uint64_t>(loader->loads), model.misses);
  if (budget > 0) {
    EXPECT_GT(c.evictions, 0u);
    EXPECT_LE(c.resident_bytes, budget);
  } else {
    EXPECT_EQ(c.evictions, 0u);
  }
  EXPECT_GT(c.hits, 0u);
}

INSTANTIATE_TEST_SUITE_P(Budgets, LruAgainstModel,
                         ::testing::Combine(::testing::Values(1, 8),
                                            ::testing::Values(0.0, 0.05, 0.25, 0.6)));

TEST(WorkingSet, HeldNodesArePinned) {
  auto loader = std::make_shared<FakeLoader>();
  WorkingSet ws(loader, {bytes_of(1) + bytes_of(2), 4});
  NodePtr held = ws.get(100);  // block 1
  for (uint64_t b = 2; b < 30; ++b) ws.get(b * 100);
  int loads = loader->loads;
  EXPECT_EQ(ws.get(100)->material, 1000u);
  EXPECT_EQ(loader->loads, loads) << "a held block was evicted";
  held.reset();
  for (uint64_t b = 2; b < 30; ++b) ws.get(b * 100);
  ws.get(100);
  EXPECT_EQ(loader->loads, loads + 28 + 1) << "an unheld block should go";
}

TEST(WorkingSet, EverythingPinnedOverrunsTheBudgetAndRecovers) {
  auto loader = std::make_shared<FakeLoader>();
  WorkingSet ws(loader, {1, 2});  // one byte: nothing fits
  std::vector<NodePtr> held;
  for (uint64_t b = 1; b <= 10; ++b) held.push_back(ws.get(b * 100));
  EXPECT_GT(ws.cache_counters().resident_bytes, 1u);
  EXPECT_EQ(ws.cache_counters().evictions, 0u);
  held.clear();
  ws.get(1100);
  CacheCounters c = ws.cache_counters();
  EXPECT_EQ(c.evictions, 10u);
  EXPECT_EQ(c.resident_bytes, bytes_of(11));
  EXPECT_GE(c.peak_bytes, c.resident_bytes);
}

TEST(WorkingSet, AFailedLoadIsReportedAndRetried) {
  auto loader = std::make_shared<FakeLoader>();
  loader->fail_block = 3;
  loader->fail_times = 1;
  WorkingSet ws(loader, {0, 4});
  EXPECT_THROW(ws.get(300), StoreError);
  EXPECT_EQ(ws.get(300)->material, 3000u);
  EXPECT_EQ(ws.cache_counters().misses, 2u);
}

TEST(WorkingSet, AMissingSlotIsAStoreError) {
  WorkingSet ws(std::make_shared<FakeLoader>(), {0, 1});
  try {
    ws.get(1 * 100 + 7);  // block 1 holds 2 nodes
    FAIL() << "no error";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos) << e.what();
  }
}

// A toy expander: a terminal whose material is the first parameter.
class ToyExpander final : public Expander {
 public:
  Node expand(const Node& d) const override {
    ++calls;
    Node n;
    n.kind = NodeKind::Terminal;
    n.material = static_cast<uint32_t>(d.params.at(0));
    return n;
  }
  mutable std::atomic<int> calls{0};
};

TEST(WorkingSet, ExpansionsAreCachedUnderTheirIdAndCounted) {
  constexpr uint32_t kToy = kMaxExpanders - 1;
  static auto toy = std::make_shared<ToyExpander>();
  register_expander(kToy, toy);
  ASSERT_EQ(&expander(kToy), toy.get());
  auto graph = std::make_shared<MemoryGraph>();
  Node leaf;
  leaf.kind = NodeKind::Terminal;
  leaf.material = 7;
  NodeId id = graph->add(leaf);
  WorkingSet ws(std::static_pointer_cast<NodeSource>(graph), {0, 4});
  EXPECT_EQ(ws.get(id)->material, 7u);  // passes through to the graph
  Node d;
  d.kind = NodeKind::Deferred;
  d.expander = kToy;
  d.params = {42};
  int before = toy->calls;
  EXPECT_EQ(ws.expand(99, d)->material, 42u);
  EXPECT_EQ(ws.expand(99, d)->material, 42u);
  EXPECT_EQ(toy->calls, before + 1);
  CacheCounters c = ws.cache_counters();
  EXPECT_EQ(c.expansions, 1u);
  EXPECT_EQ(c.hits, 1u);
  EXPECT_EQ(c.misses, 1u);
  EXPECT_EQ(c.store_reads, 0u);
}

}  // namespace
}  // namespace boxwood

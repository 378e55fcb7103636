// The working set and the store under many threads (run these under
// ThreadSanitizer: -DBOXWOOD_SANITIZE=thread, --gtest_filter='*Concurrent*').
#include <gtest/gtest.h>

#include <thread>

#include "core/render.h"
#include "fake_loader.h"
#include "store/node_store.h"
#include "store_support.h"
#include "support.h"

namespace boxwood {
namespace {

using test::FakeLoader;

TEST(WorkingSetConcurrent, ThreadsSeeTheRightNodesUnderEviction) {
  const int threads = 4, gets = 20000, blocks = 200;
  uint64_t all = 0;
  for (uint64_t b = 1; b <= blocks; ++b) all += test::fake_block_bytes(b);
  auto loader = std::make_shared<FakeLoader>();
  WorkingSet ws(loader, {all / 5, 8});
  std::atomic<int> wrong{0};
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&, t] {
      test::Rng r(static_cast<uint64_t>(t) + 1);
      std::vector<NodePtr> held;  // some nodes kept a while: their blocks are pinned
      for (int i = 0; i < gets; ++i) {
        uint64_t b = static_cast<uint64_t>(r.chance(0.7) ? r.integer(1, 20) : r.integer(1, blocks));
        uint32_t slot = static_cast<uint32_t>(r.integer(0, static_cast<int>(FakeLoader::nodes_in(b) - 1)));
        NodePtr n = ws.get(FakeLoader::id(b, slot));
        if (n->material != FakeLoader::material(b, slot)) ++wrong;
        if (r.chance(0.01)) held.push_back(n);
        if (held.size() > 8) held.erase(held.begin());
      }
    });
  }
  for (auto& th : pool) th.join();
  EXPECT_EQ(wrong, 0);
  CacheCounters c = ws.cache_counters();
  EXPECT_EQ(c.hits + c.misses, static_cast<uint64_t>(threads * gets));
  EXPECT_EQ(c.misses, static_cast<uint64_t>(loader->loads.load()));
  EXPECT_GT(c.evictions, 0u);
  EXPECT_LE(c.resident_bytes, all / 5) << "nothing is held any more, so the budget holds";
}

TEST(WorkingSetConcurrent, ABlockWantedByManyThreadsIsReadOnce) {
  auto loader = std::make_shared<FakeLoader>();
  loader->delay = std::chrono::milliseconds(50);
  WorkingSet ws(loader, {0, 4});
  std::vector<std::thread> pool;
  std::atomic<int> wrong{0};
  for (int t = 0; t < 4; ++t)
    pool.emplace_back([&] {
      if (ws.get(FakeLoader::id(7, 1))->material != FakeLoader::material(7, 1)) ++wrong;
    });
  for (auto& th : pool) th.join();
  EXPECT_EQ(wrong, 0);
  EXPECT_EQ(loader->loads, 1);
  CacheCounters c = ws.cache_counters();
  EXPECT_EQ(c.misses, 1u);
  EXPECT_EQ(c.hits, 3u);
}

TEST(WorkingSetConcurrent, AFailingLoadWakesTheWaiters) {
  auto loader = std::make_shared<FakeLoader>();
  loader->delay = std::chrono::milliseconds(20);
  loader->fail_block = 3;
  loader->fail_times = 1000;
  WorkingSet ws(loader, {0, 2});
  std::vector<std::thread> pool;
  std::atomic<int> errors{0};
  for (int t = 0; t < 4; ++t)
    pool.emplace_back([&] {
      try {
        ws.get(FakeLoader::id(3, 0));
      } catch (const StoreError&) {
        ++errors;
      }
    });
  for (auto& th : pool) th.join();
  EXPECT_EQ(errors, 4);
}

TEST(WorkingSetConcurrent, AStoreRenderedByManyThreadsUnderASmallBudget) {
  test::TempDir d;
  test::build_builtin("city?unique=1&size=1", d.path("u.db"), {8 << 10});
  RenderSettings one;
  one.width = 64;
  one.height = 48;
  one.threads = 1;
  Scene whole = open_store(d.path("u.db"), 0);
  Image want = render(whole, whole.views[0], one).image;
  RenderSettings many = one;
  many.threads = 4;
  Scene small = open_store(d.path("u.db"), 512 << 10);
  EXPECT_TRUE(test::same_pixels(render(small, small.views[0], many).image, want));
  EXPECT_GT(small.nodes->cache_counters().evictions, 0u);
}

}  // namespace
}  // namespace boxwood

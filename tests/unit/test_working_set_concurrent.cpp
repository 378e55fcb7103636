// The working set and the store under many threads. Run these under
// ThreadSanitizer: configure with -DBOXWOOD_SANITIZE=thread and run
// boxwood_tests --gtest_filter='WorkingSetConcurrent.*'.
#include <gtest/gtest.h>

#include <thread>

#include "core/trace.h"
#include "store/node_store.h"
#include "tests/fake_loader.h"
#include "tests/store_support.h"
#include "tests/support.h"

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
        uint32_t slot =
            static_cast<uint32_t>(r.integer(0, static_cast<int>(FakeLoader::nodes_in(b) - 1)));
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

// Plain threads tracing rays through one store-backed working set (no TBB:
// ThreadSanitizer cannot see oneTBB's own synchronisation, which is not
// instrumented). Every hit must be the one the in-memory scene gives.
TEST(WorkingSetConcurrent, ThreadsTracingOneStoreUnderASmallBudget) {
  test::TempDir d;
  // The shared city in 1 KiB clusters, under a budget of a few of them.
  test::build_builtin("city", d.path("c.db"), {1 << 10});
  Scene mem = load_builtin("city");
  Scene st = open_store(d.path("c.db"), {.budget_bytes = 24 << 10});
  const View& view = mem.views[0];
  const int w = 48, h = 36, threads = 4;
  std::vector<Hit> want(static_cast<size_t>(w * h));
  TraceCounters mc;
  Tracer reference(mem, mc);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i)
      want[static_cast<size_t>(j * w + i)] =
          reference.nearest(RayType::Primary, test::pixel_ray(view, w, h, i, j), 0, kInfinity, {});
  std::atomic<int> wrong{0}, errors{0};
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&, t] {
      TraceCounters c;
      Tracer tracer(st, c);
      try {
        // Each thread its own order over the pixels, twice round.
        for (int k = 0; k < 2 * w * h; ++k) {
          int p = (k * (7 + 2 * t) + 13 * t) % (w * h);
          Hit got = tracer.nearest(RayType::Primary, test::pixel_ray(view, w, h, p % w, p / w), 0,
                                   kInfinity, {});
          const Hit& e = want[static_cast<size_t>(p)];
          if (got.t != e.t || got.surface != e.surface || got.material != e.material) ++wrong;
        }
      } catch (const std::exception&) {
        ++errors;
      }
    });
  }
  for (auto& th : pool) th.join();
  EXPECT_EQ(errors, 0);
  EXPECT_EQ(wrong, 0);
  CacheCounters c = st.nodes->cache_counters();
  EXPECT_GT(c.evictions, 0u);
  EXPECT_GT(c.store_reads, 0u);
}

}  // namespace
}  // namespace boxwood

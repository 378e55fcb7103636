// A store replaced by a rename while it is open — an edit published by
// another process, a new build — is not read by the open NodeStore: every
// connection, even one opened after the rename, reads the file it was opened
// from, so a render never mixes two versions of a store.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <thread>

#include "store/node_store.h"
#include "tests/store_support.h"

namespace boxwood {
namespace {

struct Seen {
  size_t nodes = 0;
  uint64_t bytes = 0;
  bool operator==(const Seen&) const = default;
};

std::vector<Seen> clusters(NodeStore& s, int count) {
  std::vector<Seen> out;
  for (int c = 1; c <= count; ++c) {
    Block b = s.load(static_cast<uint64_t>(c));
    out.push_back({b.nodes.size(), b.read_bytes});
  }
  return out;
}

TEST(StoreReplaced, AnOpenStoreReadsOnlyTheFileItOpened) {
  test::TempDir d;
  test::build_builtin("city", d.path("a.db"));
  test::build_builtin("vdb", d.path("b.db"));
  const int kClusters = 3;  // the city has three, the level set many more
  {
    NodeStore b(d.path("b.db"), {});
    NodeStore a(d.path("a.db"), {});
    ASSERT_NE(clusters(a, kClusters), clusters(b, kClusters)) << "the two stores must differ";
  }
  std::filesystem::copy_file(d.path("a.db"), d.path("s.db"));
  NodeStore store(d.path("s.db"), {});
  const std::vector<Seen> want = clusters(store, kClusters);
  std::filesystem::rename(d.path("b.db"), d.path("s.db"));
  // Many threads at once: the pool's one connection is not enough, so most
  // threads open connections of their own, after the rename.
  std::atomic<int> wrong{0}, failed{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t)
    threads.emplace_back([&] {
      for (int i = 0; i < 50; ++i) try {
          if (clusters(store, kClusters) != want) wrong++;
        } catch (const std::exception&) {
          failed++;
        }
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(wrong, 0) << "clusters of the new file read into the old store";
  EXPECT_EQ(failed, 0);
  // Opened again, the path gives the new file.
  NodeStore again(d.path("s.db"), {});
  EXPECT_NE(clusters(again, kClusters), want);
}

}  // namespace
}  // namespace boxwood

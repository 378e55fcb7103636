// A BlockLoader for the working-set tests: block k holds (k % 5) + 1 nodes,
// node i of it with material 1000k + i, so that blocks differ in size and
// every node says where it came from. Safe to call from many threads.
#pragma once
#include <atomic>
#include <chrono>
#include <thread>

#include "store/store_error.h"
#include "store/working_set.h"

namespace boxwood::test {

class FakeLoader final : public BlockLoader {
 public:
  static NodeId id(uint64_t block, uint32_t slot) { return block * 100 + slot; }
  static uint32_t material(uint64_t block, uint32_t slot) {
    return static_cast<uint32_t>(1000 * block + slot);
  }
  static uint64_t nodes_in(uint64_t block) { return block % 5 + 1; }

  BlockRef locate(NodeId id) const override { return {id / 100, static_cast<uint32_t>(id % 100)}; }
  Block load(uint64_t block) override {
    ++loads;
    if (delay.count() > 0) std::this_thread::sleep_for(delay);
    if (block == fail_block && fail_times.fetch_sub(1) > 0)
      throw StoreError("fake: block " + std::to_string(block) + " cannot be read");
    Block b;
    for (uint32_t i = 0; i < nodes_in(block); ++i) {
      Node n;
      n.kind = NodeKind::Terminal;
      n.material = material(block, i);
      b.nodes.push_back(n);
    }
    b.read_bytes = 10 * b.nodes.size();
    return b;
  }
  std::string name() const override { return "fake"; }

  std::atomic<int> loads{0};
  uint64_t fail_block = ~uint64_t{0};
  std::atomic<int> fail_times{0};
  std::chrono::milliseconds delay{0};
};

inline uint64_t fake_block_bytes(uint64_t block) {
  return WorkingSet::block_bytes(FakeLoader().load(block));
}

}  // namespace boxwood::test

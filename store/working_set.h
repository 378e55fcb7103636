// The working set: an LRU cache of node blocks under a byte budget, in front
// of a loader (the store's clusters) and of the expanders (core/expander.h).
// Nodes are handed out as NodePtrs aliasing their block, so a render holding a
// node pins its block; only blocks nobody holds are evicted, which is why
// eviction never changes the image. No SQLite here: a loader is anything that
// can produce a block of nodes by key.
#pragma once
#include <atomic>
#include <condition_variable>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/access_trace.h"
#include "core/node.h"

namespace boxwood {

// Nodes loaded, kept and evicted together: a stored cluster, an expansion.
struct Block {
  std::vector<Node> nodes;
  uint64_t read_bytes = 0;  // bytes read from storage to make it
};

// Where node `id` lives: a block and its index in it.
struct BlockRef {
  uint64_t block = 0;
  uint32_t slot = 0;
};

class BlockLoader {
 public:
  virtual ~BlockLoader() = default;
  virtual BlockRef locate(NodeId id) const = 0;
  // Reads or computes a block; throws (StoreError) when it cannot. Called
  // from many threads at once, for different blocks.
  virtual Block load(uint64_t block) = 0;
  // The source as messages name it (the store's path).
  virtual std::string name() const = 0;
};

struct WorkingSetOptions {
  uint64_t budget_bytes = 0;  // 0: unlimited
  int stripes = 16;           // lock stripes, rounded up to a power of two
  // False throws every expansion away once its ray is done (each ray
  // subdivides again): the baseline that measures what keeping them is worth.
  bool keep_expansions = true;
};

class WorkingSet final : public NodeSource {
 public:
  // In front of a loader: every node comes through the cache.
  WorkingSet(std::shared_ptr<BlockLoader> loader, WorkingSetOptions options);
  // In front of a source that holds its nodes anyway (a MemoryGraph): get()
  // passes through and only expansions are cached.
  WorkingSet(std::shared_ptr<NodeSource> nodes, WorkingSetOptions options);
  ~WorkingSet() override;

  NodePtr get(NodeId id) override;
  // Cached under `id` (derived_id for inline children): expanding again after
  // an eviction makes the same nodes, expanders being pure functions.
  NodePtr expand(NodeId id, const Node& deferred) override;
  bool keeps_expansions() const override { return keep_expansions_; }
  void note_reuse(NodeId id, const Node& expansion) override;
  void add_reuses(uint64_t n) override { reuses_ += n; }
  CacheCounters cache_counters() const override;
  // In front of a source that holds its nodes, get() passes through: so
  // does this.
  const MemoryGraph* resident_graph() const override {
    return loader_ ? nullptr : nodes_->resident_graph();
  }

  // What a block counts against the budget: its nodes (node_bytes) and the
  // cache's own bookkeeping for it.
  static uint64_t block_bytes(const Block& b);

 private:
  enum class Space : uint32_t { Loaded, Expanded };
  struct Key {
    uint64_t value;
    Space space;
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    size_t operator()(const Key& k) const;
  };
  struct Entry {
    Key key;
    std::shared_ptr<const Block> block;  // empty while being loaded
    uint64_t bytes = 0;
    uint64_t tick = 0;  // last use, on the cache's clock
    std::list<Entry*>::iterator lru;
  };
  struct Stripe {
    std::mutex mutex;
    std::condition_variable loaded;
    std::unordered_map<Key, Entry, KeyHash> entries;  // nodes stay put: Entry* are stable
    std::list<Entry*> lru;                            // loaded blocks, most recently used first
    uint64_t hits = 0, misses = 0, evictions = 0;
    uint64_t store_reads = 0, store_bytes = 0, expansions = 0;
  };

  Stripe& stripe_of(const Key& k);
  static BlockKind kind_of(const Key& k);  // for the access trace
  template <class Load>
  std::shared_ptr<const Block> fetch(Key key, Load&& load);
  void touch(Stripe& s, Entry& e);
  void evict_to_budget();

  std::shared_ptr<BlockLoader> loader_;
  std::shared_ptr<NodeSource> nodes_;
  uint64_t budget_;
  bool keep_expansions_;
  std::vector<std::unique_ptr<Stripe>> stripes_;
  std::atomic<uint64_t> clock_{0};
  std::atomic<uint64_t> resident_{0}, peak_{0};
  std::atomic<uint64_t> expand_ns_{0}, discarded_expansions_{0}, reuses_{0};
};

}  // namespace boxwood

#include "store/working_set.h"
#include "base/hash.h"

#include <bit>
#include <chrono>

#include "core/expander.h"
#include "store/store_error.h"

namespace boxwood {

namespace {

// The cache's own memory per block: its hash-map node and Entry, its LRU link
// and its shared_ptr control block.
constexpr uint64_t kBookkeepingBytes = 160;

}  // namespace

size_t WorkingSet::KeyHash::operator()(const Key& k) const {
  return static_cast<size_t>(mix64(k.value ^ (static_cast<uint64_t>(k.space) * kGoldenGamma)));
}

WorkingSet::WorkingSet(std::shared_ptr<BlockLoader> loader, WorkingSetOptions o)
    : loader_(std::move(loader)), budget_(o.budget_bytes), keep_expansions_(o.keep_expansions) {
  size_t n = std::bit_ceil(static_cast<size_t>(std::max(o.stripes, 1)));
  for (size_t i = 0; i < n; ++i) stripes_.push_back(std::make_unique<Stripe>());
}

WorkingSet::WorkingSet(std::shared_ptr<NodeSource> nodes, WorkingSetOptions o)
    : WorkingSet(std::shared_ptr<BlockLoader>(), o) {
  nodes_ = std::move(nodes);
}

WorkingSet::~WorkingSet() = default;

uint64_t WorkingSet::block_bytes(const Block& b) {
  uint64_t bytes =
      sizeof(Block) + kBookkeepingBytes + (b.nodes.capacity() - b.nodes.size()) * sizeof(Node);
  for (const Node& n : b.nodes) bytes += node_bytes(n);
  return bytes;
}

BlockKind WorkingSet::kind_of(const Key& k) {
  return k.space == Space::Loaded ? BlockKind::Stored : BlockKind::Expansion;
}

WorkingSet::Stripe& WorkingSet::stripe_of(const Key& k) {
  return *stripes_[KeyHash{}(k) & (stripes_.size() - 1)];
}

void WorkingSet::touch(Stripe& s, Entry& e) {
  e.tick = clock_.fetch_add(1, std::memory_order_relaxed) + 1;
  if (s.lru.begin() != e.lru) s.lru.splice(s.lru.begin(), s.lru, e.lru);
}

// New references to a block are handed out only here, under its stripe's lock:
// so a block whose use_count() is 1 under that lock is held by nobody but the
// cache, and stays so until the lock is released.
template <class Load>
std::shared_ptr<const Block> WorkingSet::fetch(Key key, Load&& load) {
  Stripe& s = stripe_of(key);
  std::unique_lock lock(s.mutex);
  for (;;) {
    auto it = s.entries.find(key);
    if (it == s.entries.end()) break;
    if (it->second.block) {
      s.hits++;
      touch(s, it->second);
      note_access(kind_of(key), key.value, it->second.bytes);
      return it->second.block;
    }
    // Another thread is bringing it in: wait for it rather than read it twice.
    // If that load fails, the entry goes and this thread tries itself.
    s.loaded.wait(lock);
  }
  s.misses++;
  Entry& e = s.entries.try_emplace(key).first->second;
  e.key = key;
  lock.unlock();

  std::shared_ptr<const Block> block;
  try {
    block = std::make_shared<const Block>(load());
  } catch (...) {
    lock.lock();
    s.entries.erase(key);
    lock.unlock();
    s.loaded.notify_all();
    throw;
  }
  uint64_t bytes = block_bytes(*block);
  note_access(kind_of(key), key.value, bytes);

  lock.lock();
  e.block = block;
  e.bytes = bytes;
  s.lru.push_front(&e);
  e.lru = s.lru.begin();
  e.tick = clock_.fetch_add(1, std::memory_order_relaxed) + 1;
  if (key.space == Space::Loaded) {
    s.store_reads++;
    s.store_bytes += block->read_bytes;
  } else {
    s.expansions++;
  }
  uint64_t now = resident_.fetch_add(bytes) + bytes;
  uint64_t peak = peak_.load();
  while (now > peak && !peak_.compare_exchange_weak(peak, now)) {
  }
  lock.unlock();
  s.loaded.notify_all();
  evict_to_budget();  // `block` is held here, so it stays
  return block;
}

void WorkingSet::evict_to_budget() {
  if (budget_ == 0) return;
  std::vector<std::shared_ptr<const Block>> evicted;  // freed after the locks are released
  while (resident_.load() > budget_) {
    // The least recently used block nobody holds, over all stripes (one stripe
    // lock at a time): with one thread, exactly LRU whatever the stripe count.
    Stripe* best = nullptr;
    Key best_key{};
    uint64_t best_tick = ~uint64_t{0};
    for (auto& sp : stripes_) {
      std::lock_guard lock(sp->mutex);
      for (auto it = sp->lru.rbegin(); it != sp->lru.rend(); ++it) {
        if ((*it)->block.use_count() > 1) continue;  // pinned: a render holds a node of it
        if ((*it)->tick < best_tick) {
          best = sp.get();
          best_key = (*it)->key;
          best_tick = (*it)->tick;
        }
        break;
      }
    }
    if (!best) return;  // everything resident is in use
    std::lock_guard lock(best->mutex);
    auto it = best->entries.find(best_key);
    if (it == best->entries.end() || it->second.tick != best_tick ||
        it->second.block.use_count() != 1)
      continue;  // used or evicted meanwhile: look again
    Entry& e = it->second;
    evicted.push_back(std::move(e.block));
    best->lru.erase(e.lru);
    resident_ -= e.bytes;
    best->evictions++;
    best->entries.erase(it);
  }
}

NodePtr WorkingSet::get(NodeId id) {
  if (!loader_) return nodes_->get(id);
  BlockRef ref = loader_->locate(id);
  std::shared_ptr<const Block> b =
      fetch({ref.block, Space::Loaded}, [&] { return loader_->load(ref.block); });
  if (ref.slot >= b->nodes.size())
    throw StoreError(loader_->name() + ": node " + std::to_string(id) + " is missing (its block, " +
                     std::to_string(ref.block) + ", holds " + std::to_string(b->nodes.size()) +
                     " nodes)");
  const Node* n = &b->nodes[ref.slot];
  return NodePtr(std::move(b), n);
}

NodePtr WorkingSet::expand(NodeId id, const Node& deferred) {
  auto timed_expand = [&] {
    auto start = std::chrono::steady_clock::now();
    Node n = expander(deferred.expander).expand(deferred);
    expand_ns_ += static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                            std::chrono::steady_clock::now() - start)
                                            .count());
    return n;
  };
  if (!keep_expansions_) {
    discarded_expansions_++;
    return std::make_shared<const Node>(timed_expand());
  }
  std::shared_ptr<const Block> b = fetch({id, Space::Expanded}, [&] {
    Block block;
    block.nodes.push_back(timed_expand());
    return block;
  });
  const Node* n = &b->nodes[0];
  return NodePtr(std::move(b), n);
}

void WorkingSet::note_reuse(NodeId id, const Node& expansion) {
  // What fetch() would record: the one-node block's bytes.
  if (access_tracing())
    note_access(BlockKind::Expansion, id,
                sizeof(Block) + kBookkeepingBytes + node_bytes(expansion));
}

CacheCounters WorkingSet::cache_counters() const {
  CacheCounters c;
  for (const auto& sp : stripes_) {
    std::lock_guard lock(sp->mutex);
    c.hits += sp->hits;
    c.misses += sp->misses;
    c.evictions += sp->evictions;
    c.store_reads += sp->store_reads;
    c.store_bytes += sp->store_bytes;
    c.expansions += sp->expansions;
  }
  c.hits += reuses_.load();
  c.expansions += discarded_expansions_.load();
  c.expand_ns = expand_ns_.load();
  c.resident_bytes = resident_.load();
  c.peak_bytes = peak_.load();
  c.budget_bytes = budget_;
  return c;
}

}  // namespace boxwood

#include "service/tile_cache.h"

namespace boxwood {

Bytes TileCache::get_or_compute(const std::string& key, const std::function<Bytes()>& compute) {
  std::promise<Bytes> promise;
  {
    std::unique_lock lock(mutex_);
    if (auto it = index_.find(key); it != index_.end()) {
      lru_.splice(lru_.begin(), lru_, it->second);
      counters_.hits++;
      return it->second->bytes;
    }
    if (auto it = in_flight_.find(key); it != in_flight_.end()) {
      std::shared_future<Bytes> pending = it->second;
      counters_.coalesced++;
      lock.unlock();
      return pending.get();
    }
    counters_.misses++;
    in_flight_.emplace(key, promise.get_future().share());
  }
  try {
    Bytes bytes = compute();
    std::lock_guard lock(mutex_);
    insert_locked(key, bytes);
    in_flight_.erase(key);
    promise.set_value(bytes);
    return bytes;
  } catch (...) {
    std::lock_guard lock(mutex_);
    in_flight_.erase(key);
    promise.set_exception(std::current_exception());
    throw;
  }
}

void TileCache::insert_locked(const std::string& key, Bytes bytes) {
  size_t size = bytes->size() + key.size();
  if (size > budget_ / 4 || index_.count(key)) return;  // one entry never crowds out the rest
  lru_.push_front({key, std::move(bytes)});
  index_[key] = lru_.begin();
  used_ += size;
  while (used_ > budget_) {
    Entry& last = lru_.back();
    used_ -= last.bytes->size() + last.key.size();
    index_.erase(last.key);
    lru_.pop_back();
    counters_.evictions++;
  }
}

TileCacheCounters TileCache::counters() const {
  std::lock_guard lock(mutex_);
  TileCacheCounters c = counters_;
  c.entries = index_.size();
  c.bytes = used_;
  c.budget_bytes = budget_;
  return c;
}

}  // namespace boxwood

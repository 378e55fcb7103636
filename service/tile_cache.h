// Encoded images by ETag, least recently used first out, bounded by bytes.
// Requests for a key being computed wait for that computation instead of
// starting their own (single flight), so a burst for one tile renders it once.
#pragma once
#include <cstdint>
#include <functional>
#include <future>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>

namespace boxwood {

using Bytes = std::shared_ptr<const std::string>;

struct TileCacheCounters {
  uint64_t hits = 0, misses = 0, coalesced = 0, evictions = 0;
  uint64_t entries = 0, bytes = 0, budget_bytes = 0;
};

class TileCache {
 public:
  explicit TileCache(size_t budget_bytes) : budget_(budget_bytes) {}

  // The cached bytes of `key`, or those `compute` returns (stored if they fit).
  // An exception from `compute` reaches every caller waiting for it, and
  // nothing is stored.
  Bytes get_or_compute(const std::string& key, const std::function<Bytes()>& compute);

  TileCacheCounters counters() const;

 private:
  struct Entry {
    std::string key;
    Bytes bytes;
  };
  void insert_locked(const std::string& key, Bytes bytes);

  mutable std::mutex mutex_;
  size_t budget_, used_ = 0;
  std::list<Entry> lru_;  // front: most recent
  std::unordered_map<std::string, std::list<Entry>::iterator> index_;
  std::unordered_map<std::string, std::shared_future<Bytes>> in_flight_;
  TileCacheCounters counters_;
};

}  // namespace boxwood

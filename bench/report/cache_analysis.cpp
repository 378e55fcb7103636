#include "bench/report/cache_analysis.h"

#include <algorithm>
#include <limits>
#include <set>
#include <unordered_map>
#include <utility>

namespace boxwood {

namespace {

// A block by kind and id: ids are unique within a kind.
uint64_t key_of(const BlockAccess& a) {
  return a.block * 2 + static_cast<uint64_t>(a.kind);
}

// Sums over positions, with point updates: Fenwick's tree.
class Fenwick {
 public:
  explicit Fenwick(size_t n) : t_(n + 1, 0) {}
  void add(size_t i, int64_t v) {
    for (++i; i < t_.size(); i += i & (~i + 1)) t_[i] += v;
  }
  int64_t prefix(size_t i) const {  // the sum over [0, i)
    int64_t s = 0;
    for (; i > 0; i -= i & (~i + 1)) s += t_[i];
    return s;
  }

 private:
  std::vector<int64_t> t_;
};

}  // namespace

uint64_t access_count(std::span<const BlockAccess> trace) {
  uint64_t n = 0;
  for (const BlockAccess& a : trace) n += a.repeats;
  return n;
}

std::vector<uint64_t> lru_stack_distances(std::span<const BlockAccess> trace) {
  // Each block's bytes stand at the position of its latest use: the distance
  // of a use is the bytes standing after the block's previous use, its own
  // included.
  Fenwick standing(trace.size());
  std::unordered_map<uint64_t, size_t> last;  // block → position of its latest use
  std::vector<uint64_t> out(trace.size());
  for (size_t i = 0; i < trace.size(); ++i) {
    const BlockAccess& a = trace[i];
    auto bytes = static_cast<int64_t>(a.bytes);
    auto [it, fresh] = last.try_emplace(key_of(a), i);
    if (fresh) {
      out[i] = kColdMiss;
    } else {
      size_t j = it->second;
      out[i] = static_cast<uint64_t>(standing.prefix(i) - standing.prefix(j + 1) + bytes);
      standing.add(j, -bytes);
      it->second = i;
    }
    standing.add(i, bytes);
  }
  return out;
}

uint64_t lru_misses(std::span<const uint64_t> distances, uint64_t budget) {
  uint64_t misses = 0;
  for (uint64_t d : distances) misses += d == kColdMiss || d > budget;
  return misses;
}

uint64_t min_misses(std::span<const BlockAccess> trace, uint64_t budget) {
  // Each record's next use of the same block (trace.size(): never).
  std::vector<size_t> next(trace.size());
  std::unordered_map<uint64_t, size_t> upcoming;
  for (size_t i = trace.size(); i-- > 0;) {
    auto it = upcoming.find(key_of(trace[i]));
    next[i] = it == upcoming.end() ? trace.size() : it->second;
    upcoming[key_of(trace[i])] = i;
  }
  // Resident blocks by next use, farthest last.
  std::set<std::pair<size_t, uint64_t>> by_next;
  std::unordered_map<uint64_t, std::pair<size_t, uint64_t>> resident;  // block → (next use, bytes)
  uint64_t used = 0, misses = 0;
  for (size_t i = 0; i < trace.size(); ++i) {
    uint64_t k = key_of(trace[i]);
    auto it = resident.find(k);
    if (it != resident.end()) {
      by_next.erase({it->second.first, k});
      it->second.first = next[i];
      by_next.insert({next[i], k});
      continue;
    }
    ++misses;
    resident[k] = {next[i], trace[i].bytes};
    by_next.insert({next[i], k});
    used += trace[i].bytes;
    while (used > budget && by_next.size() > 1) {
      auto victim = std::prev(by_next.end());
      if (victim->second == k) victim = std::prev(victim);  // the block just admitted stays
      used -= resident[victim->second].second;
      resident.erase(victim->second);
      by_next.erase(victim);
    }
  }
  return misses;
}

std::vector<uint64_t> working_set_bytes(std::span<const BlockAccess> trace, uint64_t pixels,
                                        uint64_t tau) {
  // A use at time a puts its block in W(t, τ) for t in [a, a + τ): per block,
  // the union of those intervals, its bytes added over it by differences.
  std::vector<int64_t> delta(static_cast<size_t>(pixels) + 1, 0);
  std::unordered_map<uint64_t, std::pair<uint64_t, uint64_t>> open;  // block → [from, to)
  auto close = [&](const std::pair<uint64_t, uint64_t>& span, uint64_t bytes) {
    delta[static_cast<size_t>(span.first)] += static_cast<int64_t>(bytes);
    delta[static_cast<size_t>(std::min(span.second, pixels))] -= static_cast<int64_t>(bytes);
  };
  std::unordered_map<uint64_t, uint64_t> bytes_of;
  for (const BlockAccess& a : trace) {
    uint64_t k = key_of(a);
    bytes_of[k] = a.bytes;
    auto [it, fresh] = open.try_emplace(k, a.time, a.time + tau);
    if (fresh) continue;
    if (a.time <= it->second.second) {
      it->second.second = a.time + tau;  // overlaps: extend
    } else {
      close(it->second, a.bytes);
      it->second = {a.time, a.time + tau};
    }
  }
  for (const auto& [k, span] : open) close(span, bytes_of[k]);
  std::vector<uint64_t> w(static_cast<size_t>(pixels));
  int64_t run = 0;
  for (size_t t = 0; t < w.size(); ++t) w[t] = static_cast<uint64_t>(run += delta[t]);
  return w;
}

uint64_t distinct_bytes(std::span<const BlockAccess> trace) {
  std::unordered_map<uint64_t, uint64_t> bytes;
  for (const BlockAccess& a : trace) bytes[key_of(a)] = a.bytes;
  uint64_t sum = 0;
  for (const auto& [k, b] : bytes) sum += b;
  return sum;
}

}  // namespace boxwood

// What a cache researcher asks of an access trace (core/access_trace.h), each
// answered for every budget at once from one pass, without re-rendering:
//
// - LRU's misses at every byte budget, by Mattson's stack algorithm weighted by
//   bytes: an access hits a byte-budgeted LRU cache of B bytes exactly when the
//   blocks used since that block's previous access, with it, take at most B
//   bytes (the cache holds the longest prefix of the LRU stack that fits).
// - Belady's MIN at a budget: on a miss, evict the block used farthest in the
//   future. With blocks of one size no policy misses less; with blocks of
//   many sizes the exact optimum is NP-hard and MIN is the standard bound.
// - Denning's working set W(t, τ): the bytes of the distinct blocks used in
//   the window (t − τ, t] of logical time (pixels), the paper's "graphical
//   working set".
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "core/access_trace.h"

namespace boxwood {

// Accesses in the trace, counting repeats (each record is 1 + repeats - 1).
uint64_t access_count(std::span<const BlockAccess> trace);

// The byte-weighted LRU stack distance of each record's first access (the
// bytes of the distinct blocks used since that block's previous access, its
// own included), or kColdMiss for a block's first use. A record's repeats are
// at distance its own bytes: they always hit (the block was just used).
constexpr uint64_t kColdMiss = ~uint64_t{0};
std::vector<uint64_t> lru_stack_distances(std::span<const BlockAccess> trace);

// LRU's misses at a budget of `budget` bytes, from the distances.
uint64_t lru_misses(std::span<const uint64_t> distances, uint64_t budget);

// Belady's MIN at `budget` bytes: every miss admits its block (as the working
// set does), evicting the resident blocks used farthest in the future until
// the rest fit.
uint64_t min_misses(std::span<const BlockAccess> trace, uint64_t budget);

// W(t, τ) in bytes for t = 0 .. pixels - 1, τ in pixels (≥ 1).
std::vector<uint64_t> working_set_bytes(std::span<const BlockAccess> trace, uint64_t pixels,
                                        uint64_t tau);

// The bytes of all distinct blocks: a budget that holds everything.
uint64_t distinct_bytes(std::span<const BlockAccess> trace);

}  // namespace boxwood

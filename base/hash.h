// The project's hashes, each written once. Ids, sample rotations and
// generators depend on their exact bits (images, stores and cached expansions
// would change with them), so they are fixed here, not improved in place.
#pragma once
#include <cstdint>

namespace boxwood {

// The golden ratio's 64-bit fraction: splitmix64's increment.
constexpr uint64_t kGoldenGamma = 0x9E3779B97F4A7C15ull;

// splitmix64's finaliser (Steele, Lea and Flood, 2014): a bijection of 64-bit
// words whose every output bit depends on every input bit.
constexpr uint64_t mix64(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// splitmix64's stream: deterministic, the same on every machine.
struct SplitMix64 {
  uint64_t state;
  uint64_t next() { return mix64(state += kGoldenGamma); }
};

// A cheap hash of integer coordinates (a pixel, a lattice point): one
// multiply per coordinate and one mixing step.
constexpr uint64_t coord_hash(int64_t x, int64_t y, int64_t z = 0, uint64_t seed = 0) {
  uint64_t h = seed ^ (static_cast<uint64_t>(x) * kGoldenGamma) ^
               (static_cast<uint64_t>(y) * 0xC2B2AE3D27D4EB4Full) ^
               (static_cast<uint64_t>(z) * 0x165667B19E3779F9ull);
  h = (h ^ (h >> 31)) * 0xBF58476D1CE4E5B9ull;
  return h ^ (h >> 29);
}

}  // namespace boxwood

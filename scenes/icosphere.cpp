#include "scenes/icosphere.h"

#include <cmath>
#include <unordered_map>

namespace boxwood {

TriangleMesh icosphere(int levels) {
  const double g = (1 + std::sqrt(5.0)) / 2;
  TriangleMesh m;
  m.v = {{-1, g, 0},  {1, g, 0},  {-1, -g, 0}, {1, -g, 0}, {0, -1, g},  {0, 1, g},
         {0, -1, -g}, {0, 1, -g}, {g, 0, -1},  {g, 0, 1},  {-g, 0, -1}, {-g, 0, 1}};
  m.f = {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
         {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
         {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (Vec3& p : m.v) p = normalize(p);
  for (int l = 0; l < levels; ++l) {
    // Each edge's midpoint once, keyed by its two ends.
    std::unordered_map<uint64_t, uint32_t> mid;
    mid.reserve(m.f.size() * 2);
    auto middle = [&](uint32_t a, uint32_t b) {
      uint64_t key = (static_cast<uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
      auto [it, fresh] = mid.try_emplace(key, static_cast<uint32_t>(m.v.size()));
      if (fresh) m.v.push_back(normalize(m.v[a] + m.v[b]));
      return it->second;
    };
    std::vector<std::array<uint32_t, 3>> next;
    next.reserve(m.f.size() * 4);
    for (auto [a, b, c] : m.f) {
      uint32_t ab = middle(a, b), bc = middle(b, c), ca = middle(c, a);
      next.push_back({a, ab, ca});
      next.push_back({b, bc, ab});
      next.push_back({c, ca, bc});
      next.push_back({ab, bc, ca});
    }
    m.f = std::move(next);
  }
  return m;
}

}  // namespace boxwood

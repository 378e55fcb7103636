// A procedural Pittsburgh-like city: street blocks of towers, stepped
// skyscrapers, glass towers with pinnacles, gabled row houses, churches and
// mills by a river with bridges. Windows, doors, buildings and blocks are
// shared descriptions, so the instanced city is far larger than what is stored.
#pragma once
#include <cstdint>

#include "scenes/scene_json.h"

namespace boxwood {

struct CityOptions {
  // 0: one district (the paper's figure: > 38,000 terminals from < 600 stored).
  // k: 4^k districts in a quadtree of shared quadrants.
  int size = 0;
  uint32_t seed = 1;
  // No sharing above the window: every building and block is its own copy, so
  // the stored size grows with the city (the out-of-core benchmark).
  bool unique = false;
};

// A district is this wide, in metres (the quadtree repeats it).
constexpr double kDistrictSize = 720.0;

Part build_city(GeneratorContext& ctx, const CityOptions& o);

}  // namespace boxwood

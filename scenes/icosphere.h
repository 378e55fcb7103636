// An icosahedron subdivided onto the unit sphere: a closed, welded triangle
// mesh of 20·4^levels faces, for tests and benchmarks that need one of a
// given size without a file.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "core/vec.h"

namespace boxwood {

struct TriangleMesh {
  std::vector<Vec3> v;
  std::vector<std::array<uint32_t, 3>> f;  // counter-clockwise seen from outside
};

TriangleMesh icosphere(int levels);

}  // namespace boxwood

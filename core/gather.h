// The inner loop of the search: which children of a node a ray pierces. Each
// child's box is tested in the child's own frame (the ray mapped by its map),
// so this is most of a render's time. Two paths compute the same bits: a
// scalar one, the reference, and one testing a block of four children at once
// with AVX2 where the CPU has it. A block of translations maps the ray by
// three additions and keeps its direction and reciprocals.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "core/node.h"
#include "core/ray.h"

namespace boxwood {

// A pierced child: the ray in its frame, where it enters, which child, and
// the depth the tracer's stack keeps with it.
struct ChildHit {
  Ray ray;
  double t0;
  uint32_t edge;
  uint32_t depth = 0;
};

// Appends to `out`, in child order, every child whose box the ray `r` (in the
// parent's frame) meets within [tmin, tmax] by slab_test, with `depth`.
void gather_children(const ChildBlocks& children, const Ray& r, double tmin, double tmax,
                     std::vector<ChildHit>& out, uint32_t depth = 0);

// The same through one path: the scalar reference, or the AVX2 one (which
// must only be called when simd_available()).
void gather_children_scalar(const ChildBlocks& children, const Ray& r, double tmin, double tmax,
                            std::vector<ChildHit>& out, uint32_t depth = 0);
void gather_children_avx2(const ChildBlocks& children, const Ray& r, double tmin, double tmax,
                          std::vector<ChildHit>& out, uint32_t depth = 0);

// Whether the CPU has AVX2; whether gather_children uses it: by default when
// available, unless the environment has BOXWOOD_SIMD=0 (so a benchmark can
// compare both paths in one build).
bool simd_available();
bool simd_enabled();

}  // namespace boxwood

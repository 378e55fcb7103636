// The inner loop of the search: which children of a node a ray pierces. Each
// child's box is tested in the child's own frame (the ray mapped by its map),
// so this is most of a render's time. Two paths compute the same bits: a
// scalar one, the reference, and one testing a block of four children at once
// with AVX2 where the CPU has it. A block of translations maps the ray by
// three additions and keeps its direction and reciprocals.
#pragma once
#include <algorithm>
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

// The tracer's stack of pierced children. Its elements only grow in number
// (the storage's size is its capacity), so the child test writes pierced
// children in place at the top by the stores it chooses (gather.cpp), with
// no element constructed first and no capacity test per child.
class ChildStack {
 public:
  size_t size() const { return n_; }
  bool empty() const { return n_ == 0; }
  void clear() { n_ = 0; }
  ChildHit& operator[](size_t i) { return buf_[i]; }
  const ChildHit& operator[](size_t i) const { return buf_[i]; }
  const ChildHit& back() const { return buf_[n_ - 1]; }
  void pop_back() { --n_; }
  ChildHit* begin() { return buf_.data(); }
  ChildHit* end() { return buf_.data() + n_; }
  // Room for k elements past the top (written, then kept by grow()).
  ChildHit* room(size_t k) {
    if (n_ + k > buf_.size()) buf_.resize(std::max(n_ + k, 2 * buf_.size()));
    return buf_.data() + n_;
  }
  void grow(size_t k) { n_ += k; }

 private:
  std::vector<ChildHit> buf_;
  size_t n_ = 0;
};

// Appends to `out`, in child order, every child whose box the ray `r` (in the
// parent's frame) meets within [tmin, tmax] by slab_test, with `depth`.
void gather_children(const ChildBlocks& children, const Ray& r, double tmin, double tmax,
                     ChildStack& out, uint32_t depth = 0);

// The same through one path: the scalar reference, or the AVX2 one (which
// must only be called when simd_available()).
void gather_children_scalar(const ChildBlocks& children, const Ray& r, double tmin, double tmax,
                            ChildStack& out, uint32_t depth = 0);
void gather_children_avx2(const ChildBlocks& children, const Ray& r, double tmin, double tmax,
                          ChildStack& out, uint32_t depth = 0);

// Whether the CPU has AVX2; whether gather_children uses it: by default when
// available, unless the environment has BOXWOOD_SIMD=0 (so a benchmark can
// compare both paths in one build).
bool simd_available();
bool simd_enabled();

}  // namespace boxwood

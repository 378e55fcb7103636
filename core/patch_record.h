// The compact expansion of a sub-patch (what the working set caches for it)
// and how the search reads it in place. The record's bytes are the
// parameters of an expansion node (core/patch_expander.h makes them), so one
// allocation holds a split: no per-child vectors or nodes.
#pragma once
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "core/bezier.h"
#include "core/node.h"

namespace boxwood {

// The split of a sub-patch S, in S's own frame F. A child's control net is
// not stored: it is the quarter of S's that de Casteljau cuts (quarter()),
// its corners four of the grid points, its surface S's over a quarter of S's
// parameters. 520 bytes.
struct PatchRecord {
  double entry[3][4];        // S's parent's frame → F (the identity for a whole patch)
  float lo[3][4], hi[3][4];  // the children's boxes in F, axis by axis, rounded outwards
  float child_deviation[4];  // how far each child's surface is from its flat piece
                             // (bilinear_deviation)
  float deviation;           // the same for S itself
  uint32_t depth;            // splits from the whole patch
  float net[16][3];          // S's control points in F: S is exactly these floats
  float grid[9][3];          // S at (u, v) = (i/2, j/2), as grid[3i + j]: the children's corners
};

// Children are numbered as split4 makes them: q = 2·(u half) + (v half).
constexpr int kPatchChildren = 4;
constexpr size_t kPatchRecordDoubles = (sizeof(PatchRecord) + sizeof(double) - 1) / sizeof(double);

// The flat piece of one child (or of S itself): corners c00, c10, c01, c11
// and deviation.
struct PatchCorners {
  Vec3 c[4];
  double deviation;
};

// A record read in place from its node.
class PatchView {
 public:
  explicit PatchView(const Node& n)
      : m_(n.params.data()), b_(reinterpret_cast<const unsigned char*>(n.params.data())) {}

  // The children's boxes: lo then hi, axis by axis, four floats each (for
  // _mm_loadu_ps, which may read any bytes).
  const float* boxes() const {
    return reinterpret_cast<const float*>(b_ + offsetof(PatchRecord, lo));
  }
  float child_deviation(int c) const {
    return read<float>(offsetof(PatchRecord, child_deviation) +
                       sizeof(float) * static_cast<size_t>(c));
  }
  float deviation() const { return read<float>(offsetof(PatchRecord, deviation)); }
  uint32_t depth() const { return read<uint32_t>(offsetof(PatchRecord, depth)); }

  // The entry map (the record's first twelve numbers, doubles as stored) on
  // a ray, and its transpose on a normal (carrying it back to the parent).
  Ray entry_ray(const Ray& r) const {
    const double* m = m_;
    return {{m[0] * r.o.x + m[1] * r.o.y + m[2] * r.o.z + m[3],
             m[4] * r.o.x + m[5] * r.o.y + m[6] * r.o.z + m[7],
             m[8] * r.o.x + m[9] * r.o.y + m[10] * r.o.z + m[11]},
            {m[0] * r.d.x + m[1] * r.d.y + m[2] * r.d.z, m[4] * r.d.x + m[5] * r.d.y + m[6] * r.d.z,
             m[8] * r.d.x + m[9] * r.d.y + m[10] * r.d.z}};
  }
  Vec3 entry_normal(Vec3 v) const {
    const double* m = m_;
    return {m[0] * v.x + m[4] * v.y + m[8] * v.z, m[1] * v.x + m[5] * v.y + m[9] * v.z,
            m[2] * v.x + m[6] * v.y + m[10] * v.z};
  }

  // Child c's flat piece (c = -1: S's own).
  PatchCorners corners(int c) const {
    int i = c < 0 ? 0 : c / 2, j = c < 0 ? 0 : c % 2, step = c < 0 ? 2 : 1;
    PatchCorners k;
    k.c[0] = grid(i, j);
    k.c[1] = grid(i + step, j);
    k.c[2] = grid(i, j + step);
    k.c[3] = grid(i + step, j + step);
    k.deviation = c < 0 ? deviation() : child_deviation(c);
    return k;
  }
  // S's surface (its float control points).
  BezierPatch surface() const {
    float net[16][3];
    std::memcpy(net, b_ + offsetof(PatchRecord, net), sizeof net);
    BezierPatch s;
    for (size_t k = 0; k < 16; ++k) s.p[k] = {net[k][0], net[k][1], net[k][2]};
    return s;
  }

 private:
  static_assert(offsetof(PatchRecord, entry) == 0);
  static_assert(offsetof(PatchRecord, hi) == offsetof(PatchRecord, lo) + 12 * sizeof(float));

  template <class T>
  T read(size_t offset) const {
    T v;
    std::memcpy(&v, b_ + offset, sizeof v);
    return v;
  }
  Vec3 grid(int i, int j) const {
    float g[3];
    std::memcpy(g, b_ + offsetof(PatchRecord, grid) + sizeof g * static_cast<size_t>(3 * i + j),
                sizeof g);
    return {g[0], g[1], g[2]};
  }

  const double* m_;
  const unsigned char* b_;
};

}  // namespace boxwood

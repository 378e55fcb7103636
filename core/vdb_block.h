// What VDB blocks share. A block is one of OpenVDB's level-1 internal nodes
// (16³ slots of 8³-voxel leaves, 128³ voxels) made into one terminal: its
// leaves' samples and a table of its slots, packed in the node's parameters,
// walked by a 3-D DDA — slot by slot, then, in a leaf, cell by cell — in ray
// order (core/vdb_surface.h for level sets, core/vdb_fog.h for fog). Like the
// rest of core it knows nothing of OpenVDB or files: a block carries its
// samples, so what it shows is a pure function of the node.
//
// Samples sit at integer index coordinates; a voxel cell is the cube between
// eight of them, [i, i+1]³, and a leaf's 8³ cells need its 9³ samples (one
// more a side, from its neighbours).
#pragma once
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "core/node.h"

namespace boxwood {

constexpr int kVdbLeafDim = 8;                // cells per leaf edge (OpenVDB's leaf)
constexpr int kVdbSamples = kVdbLeafDim + 1;  // samples per edge: a leaf's cells and one more
constexpr int kVdbLeafValues = kVdbSamples * kVdbSamples * kVdbSamples;
constexpr int kVdbLeafCells = kVdbLeafDim * kVdbLeafDim * kVdbLeafDim;
constexpr int kVdbBlockSlots = 16;                          // leaf slots per block edge
constexpr int kVdbBlockDim = kVdbBlockSlots * kVdbLeafDim;  // voxels per block edge
constexpr int kVdbSlotCount = kVdbBlockSlots * kVdbBlockSlots * kVdbBlockSlots;

// The samples of one leaf: kVdbLeafValues values, x slowest, at index
// coordinates origin + (x, y, z), x, y, z in 0..kVdbLeafDim.
struct VdbLeafSamples {
  std::array<int, 3> origin;
  std::array<float, kVdbLeafValues> values;  // left unset by `new VdbLeafSamples[n]`
  float& at(int x, int y, int z) { return values[(x * kVdbSamples + y) * kVdbSamples + z]; }
  float at(int x, int y, int z) const { return values[(x * kVdbSamples + y) * kVdbSamples + z]; }
};

// A block's parameters: a header of doubles, then bytes (the slot table and
// the leaf records, each kind's own). Parameters are stored and copied bit
// for bit (the store writes their 8 bytes as they are), so bytes packed in
// them survive.
namespace vdb_block {

// Doubles before the bytes; each kind says what they hold.
constexpr size_t kHeader = 16;

inline const unsigned char* bytes(const Node& n) {
  return reinterpret_cast<const unsigned char*>(n.params.data() + kHeader);
}
inline unsigned char* bytes(Node& n) {
  return reinterpret_cast<unsigned char*>(n.params.data() + kHeader);
}
inline size_t byte_size(const Node& n) {
  return n.params.size() > kHeader ? (n.params.size() - kHeader) * 8 : 0;
}
template <class T>
inline T load(const unsigned char* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
template <class T>
inline void store(unsigned char* p, T v) {
  std::memcpy(p, &v, sizeof v);
}

// A block's terminal before its parameters: of kind `kind` (VoxelCells or
// FogBrick), box `half`, summary `summary` (the deferred node's, so a
// parent's copy of them stays true).
inline Node block_terminal(TerminalKind kind, Vec3 half, const Summary& summary,
                           uint32_t material) {
  Node out;
  out.kind = NodeKind::Terminal;
  out.terminal = kind;
  out.half = half;
  out.summary = summary;
  out.normal = summary.normal;
  out.material = material;
  return out;
}

// Slot and cell numbering: x·n² + y·n + z.
inline int slot_index(int x, int y, int z) {
  return (x * kVdbBlockSlots + y) * kVdbBlockSlots + z;
}
inline int cell_index(int x, int y, int z) {
  return (x * kVdbLeafDim + y) * kVdbLeafDim + z;
}
inline int sample_index(int x, int y, int z) {
  return (x * kVdbSamples + y) * kVdbSamples + z;
}

// Walks the cells of an n³ grid of unit cells that the line o + t·d crosses
// for t in [ta, tb], in order (a 3-D DDA, Amanatides & Woo): visit(i, j, k,
// t_in, t_out) for each; it returns false to stop. `inv` is 1/d per axis
// (unused for a zero component). Consecutive cells share their boundary's t
// exactly, so no piece of the ray is lost between them. Each boundary's t is
// (its coordinate − o) · inv, computed afresh (not summed), so the walk's t
// are exact functions of the cell. The axis to step is chosen without a
// branch (the next boundaries' order is what a branch predictor cannot
// learn); ties step the later axis.
template <class Visit>
inline void walk_cells(const double o[3], const double d[3], const double inv[3], double ta,
                       double tb, int n, Visit&& visit) {
  int idx[3], step[3];
  double bound[3], next[3];  // the next boundary's coordinate and t, per axis
  for (int a = 0; a < 3; ++a) {
    int i = static_cast<int>(std::floor(o[a] + ta * d[a]));
    idx[a] = i < 0 ? 0 : i >= n ? n - 1 : i;
    step[a] = d[a] > 0 ? 1 : d[a] < 0 ? -1 : 0;
    bound[a] = static_cast<double>(idx[a] + (d[a] > 0));
    next[a] = step[a] != 0 ? (bound[a] - o[a]) * inv[a] : INFINITY;
  }
  int x = idx[0], y = idx[1], z = idx[2];
  double nx = next[0], ny = next[1], nz = next[2];
  double bx = bound[0], by = bound[1], bz = bound[2];
  const double sx = step[0], sy = step[1], sz = step[2];
  double t = ta;
  for (;;) {
    bool ax = nx < ny && nx < nz, ay = !ax && ny < nz, az = !ax && !ay;
    double tn = ax ? nx : ay ? ny : nz;
    if (!visit(x, y, z, t, tn < tb ? tn : tb) || !(tn < tb)) return;
    t = tn;
    x += ax ? step[0] : 0, y += ay ? step[1] : 0, z += az ? step[2] : 0;
    if ((static_cast<unsigned>(x) >= static_cast<unsigned>(n)) |
        (static_cast<unsigned>(y) >= static_cast<unsigned>(n)) |
        (static_cast<unsigned>(z) >= static_cast<unsigned>(n)))
      return;
    bx += ax ? sx : 0.0, by += ay ? sy : 0.0, bz += az ? sz : 0.0;
    double mx = (bx - o[0]) * inv[0], my = (by - o[1]) * inv[1], mz = (bz - o[2]) * inv[2];
    nx = ax ? mx : nx, ny = ay ? my : ny, nz = az ? mz : nz;
  }
}

}  // namespace vdb_block

}  // namespace boxwood

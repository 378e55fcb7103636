// A level set's block (core/vdb_block.h) as one terminal, TerminalKind::
// VoxelCells: the leaves of one of OpenVDB's level-1 nodes that hold surface,
// each with its 9³ samples and a mask of its surface cells.
//
// The trilinear interpolant of a cell's corners has its extremes at the
// corners, so its zero set lies wholly inside the cells whose corners change
// sign: the surface cells. Each is a surface of its own (the part a hit names)
// and a point-box of the paper's kind; a ray walks the block's slots, then a
// leaf's cells, in order, and the first cell it hits is the nearest.
#pragma once
#include <functional>
#include <span>
#include <string>

#include "core/vdb_block.h"

namespace boxwood {

// How a surface cell is hit: in its box (the paper's point-box: the middle of
// the ray's chord through the hull of the cell's piece of the zero set, when
// the field changes sign along the chord; normal the gradient at the cell's
// centre), or at the first zero of the trilinear field along the ray in the
// cell (the root of a cubic), normal the gradient there.
enum class VdbAccuracy { Box = 0, Refined = 1 };

// Whether a leaf holds surface cells; if so their hull in the leaf's cells
// ([0, 8]³) and the sum of their unit gradients at the cells' centres.
bool vdb_leaf_surface(const VdbLeafSamples& leaf, Vec3* lo, Vec3* hi, Vec3* normal_sum, int* cells);

// A block's leaves, one at a time: sets leaf k's samples (k < the count). It
// may be asked for a leaf twice and must then give the same.
using VdbLeafSource = std::function<void(size_t k, VdbLeafSamples& out)>;

// The block of the level-1 node at index `origin` (a multiple of 128) from
// its `count` leaves (leaves without surface are left out), as a terminal
// whose frame is index space moved by -centre, of box `half` and summary
// `summary` (the deferred node's, so a parent's copy of them stays true).
// Each leaf is gathered into a buffer that stays in the cache, once to find
// its surface cells and, if it has any, once more straight into its record.
Node make_voxel_block(std::array<int, 3> origin, Vec3 centre, Vec3 half, const Summary& summary,
                      size_t count, const VdbLeafSource& leaf, VdbAccuracy accuracy,
                      uint32_t material);

// Empty when n's parameters are a voxel block's, else why not.
std::string check_voxel_block(const Node& n);

// The nearest cell hit within [tmin, tmax], in the block's frame: cell `part`
// (a leaf's record × 512 + its cell), surface extend_path(path, part), never
// the surface `exclude`.
bool intersect_voxel_block(const Node& n, const Ray& r, double tmin, double tmax, uint64_t path,
                           uint64_t exclude, double* t, uint32_t* part);
// The field's gradient (unit length) at point p of the block's frame in cell
// `part` (refined), or at the cell's centre (box).
Vec3 voxel_block_normal(const Node& n, uint32_t part, Vec3 p);
// The diagonal of the hull of cell `part`'s piece of the zero set: how far
// the surface may be from a hit in it, in the block's frame.
double voxel_cell_diagonal(const Node& n, uint32_t part);

// How many leaves a block holds.
size_t voxel_block_leaves(const Node& n);

// Every surface cell of a block, for checks against brute force: its part,
// its cube and the hull of its zero set in the block's frame, and its corner
// values (index dx·4 + dy·2 + dz).
struct VdbCell {
  uint32_t part = 0;
  Vec3 lo, hi, zero_lo, zero_hi;
  std::array<double, 8> corners{};
};
std::vector<VdbCell> voxel_block_cells(const Node& n);

}  // namespace boxwood

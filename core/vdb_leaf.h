// A VDB leaf as a deferred node, and the voxel cells it expands into. This file
// knows nothing of OpenVDB: a leaf carries its own samples in its parameters, so
// its expansion is a pure function of the node (stores and eviction rely on it).
//
// Samples sit at integer index coordinates. A voxel cell is the cube between
// eight samples, [i, i+1]³; the trilinear interpolant of its corners has its
// extremes at the corners, so its zero set lies wholly inside the cells whose
// corners change sign. Those cells are the terminal point-boxes.
#pragma once
#include <array>
#include <optional>
#include <string>

#include "core/builder.h"
#include "core/expander.h"

namespace boxwood {

constexpr int kVdbLeafDim = 8;                // cells per leaf edge (OpenVDB's leaf)
constexpr int kVdbSamples = kVdbLeafDim + 1;  // samples per edge: a leaf's cells and one more
constexpr int kVdbLeafValues = kVdbSamples * kVdbSamples * kVdbSamples;

// How a surface cell is hit: in its box (the paper's point-box, here the middle
// of the ray's chord through it when the field changes sign along the chord,
// normal the gradient at the cell's centre), or at the zero crossing of the
// trilinear field along the ray, normal the gradient there.
enum class VdbAccuracy { Box = 0, Refined = 1 };

// The samples of one leaf: kVdbLeafValues values, x slowest, at index
// coordinates origin + (x, y, z), x, y, z in 0..kVdbLeafDim.
struct VdbLeafSamples {
  std::array<int, 3> origin{};
  std::array<float, kVdbLeafValues> values{};
  float& at(int x, int y, int z) { return values[(x * kVdbSamples + y) * kVdbSamples + z]; }
  float at(int x, int y, int z) const { return values[(x * kVdbSamples + y) * kVdbSamples + z]; }
};

// Samples are kept two floats to a parameter (parameters are doubles; OpenVDB's
// samples are floats anyway), which halves a leaf in memory and in a store.
// A finite float pair never makes a NaN, so the bits survive every copy.
constexpr size_t kPackedSamples = (kVdbLeafValues + 1) / 2;
void pack_samples(const std::array<float, kVdbLeafValues>& v, std::vector<double>* out);
float packed_sample(const std::vector<double>& p, size_t base, size_t k);

// The deferred node of a leaf, in a frame centred on its surface cells and
// placed from index space; nullopt when no cell of the leaf holds surface.
std::optional<Part> add_vdb_leaf(GraphBuilder& builder, const VdbLeafSamples& leaf,
                                 VdbAccuracy accuracy, uint32_t material);

// A leaf's expansion: one terminal (TerminalKind::VoxelCells) holding its
// surface cells, each the point-box of the zero set's piece inside one voxel
// cell (a cell array). check_voxel_cells: empty when n's parameters have a
// cell array's shape, else why not.
std::string check_voxel_cells(const Node& n);
// The nearest cell hit within [tmin, tmax], in the leaf's frame. Box: the
// middle of the ray's chord through the cell's box (the box bounds the cell's
// piece of the zero set), taken when the field changes sign along the chord
// (ends and middle). Refined: the first zero of the trilinear field along the
// ray within the box. Cell i is surface extend_path(path, i); `exclude` is
// skipped.
bool intersect_voxel_leaf(const Node& n, const Ray& r, double tmin, double tmax, uint64_t path,
                          uint64_t exclude, double* t, uint32_t* cell);
// The field's gradient (unit length; the leaf's normal where it vanishes) at
// point `p` of the leaf's frame in cell `cell` (refined), or at the cell's
// centre (box).
Vec3 voxel_leaf_normal(const Node& n, uint32_t cell, Vec3 p);
// The diagonal of a cell's box, in the leaf's frame.
double voxel_cell_diagonal(const Node& n, uint32_t cell);

void register_vdb_expander();

}  // namespace boxwood

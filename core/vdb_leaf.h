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

#include "core/builder.h"
#include "core/expander.h"

namespace boxwood {

constexpr int kVdbLeafDim = 8;                // cells per leaf edge (OpenVDB's leaf)
constexpr int kVdbSamples = kVdbLeafDim + 1;  // samples per edge: a leaf's cells and one more
constexpr int kVdbLeafValues = kVdbSamples * kVdbSamples * kVdbSamples;

// How a surface cell is hit: in its box (the paper's point-box, here the middle
// of the ray's chord through it when the chord changes sign, normal the
// gradient at the cell's centre), or
// at the zero crossing of the trilinear field along the ray, normal the
// gradient there.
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

// The deferred node of a leaf, in a frame centred on its surface cells, with
// `def_to_node` the map from index space; nullopt when no cell of the leaf
// holds surface. `area` gets the number of surface cells.
std::optional<Part> add_vdb_leaf(GraphBuilder& builder, const VdbLeafSamples& leaf,
                                 VdbAccuracy accuracy, uint32_t material);

// A terminal that is a voxel cell (its parameters are its corner values).
bool is_voxel_cell(const Node& n);
// A voxel cell hit at the field's zero crossing (VdbAccuracy::Refined).
bool is_refined_cell(const Node& n);
// The hit in a voxel cell, in the cell's frame. Box: the middle of the ray's
// chord through the box (the box bounds the cell's piece of the zero set),
// taken when the field changes sign along the chord (ends and middle).
// Refined: the first zero of the trilinear field along the ray within
// [tmin, tmax] and the box.
bool intersect_voxel_cell(const Node& n, const Ray& r, double tmin, double tmax, double* t);
// The field's gradient at point `p` of the cell's frame (unit length; the
// cell's stored normal where it vanishes).
Vec3 voxel_cell_normal(const Node& n, Vec3 p);

void register_vdb_expander();

}  // namespace boxwood

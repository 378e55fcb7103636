// A fog volume's leaf as a terminal "brick": the density samples of a VDB leaf
// (VdbLeafSamples, trilinear between them), marched by rays that pierce it.
// Like vdb_leaf.h, it knows nothing of OpenVDB: the brick carries its samples.
#pragma once
#include <functional>
#include <optional>
#include <string>

#include "core/builder.h"
#include "core/vdb_leaf.h"

namespace boxwood {

// The brick of a leaf, a terminal whose box bounds its cells of non-zero
// density (index space is its definition frame); nullopt when the leaf is empty.
std::optional<Part> add_vdb_fog_brick(GraphBuilder& builder, const VdbLeafSamples& leaf,
                                      uint32_t material);

// Empty when n's parameters have a brick's shape (TerminalKind::FogBrick),
// else why not.
std::string check_fog_brick(const Node& n);

// Steps along the ray through the brick within [tmin, tmax], half a voxel
// long: `step(t, density · length)` at each step's middle, t in the ray's
// units (world lengths, for a unit world direction). Deterministic.
void march_fog(const Node& n, const Ray& r, double tmin, double tmax,
               const std::function<void(double t, double density_length)>& step);

}  // namespace boxwood

// A fog volume's block (core/vdb_block.h) as one terminal, TerminalKind::
// FogBrick: the density of one of OpenVDB's level-1 nodes — its leaves' 9³
// samples, trilinear between them, and its tiles' constant values — or one
// constant tile of a coarser level (a uniform block). A medium, not a
// surface: rays march it, skipping empty slots, taking constant stretches
// whole, and stepping through leaves at a step set by how much their density
// varies.
#pragma once
#include <functional>
#include <span>
#include <string>

#include "core/vdb_block.h"

namespace boxwood {

// A tile of a block: 8³ voxels of constant density, at index `origin`.
struct VdbFogTile {
  std::array<int, 3> origin{};
  float density = 0;
};

// The block of the level-1 node at index `origin` (a multiple of 128): its
// leaves (negative samples taken as 0) and its tiles, as a terminal whose
// frame is index space moved by -centre, of box `half` and summary `summary`.
Node make_fog_block(std::array<int, 3> origin, Vec3 centre, Vec3 half, const Summary& summary,
                    std::span<const VdbFogTile> tiles, std::span<const VdbLeafSamples> leaves,
                    uint32_t material);
// A box of one constant density (a tile of the grid's upper levels).
Node make_uniform_fog(Vec3 half, const Summary& summary, float density, uint32_t material);

// Empty when n's parameters are a fog block's, else why not.
std::string check_fog_block(const Node& n);

// How finely media are marched: `step` voxels where the density varies (up
// to 8× that where it varies little or not at all); a shadow ray marches at
// twice the step.
struct FogMarch {
  double step = 1;
};

// Steps along the ray through the block within [tmin, tmax]: `step(t,
// density · length)` at each step's middle, t in the ray's units, in order.
// Deterministic (a pure function of the node and the ray).
void march_fog(const Node& n, const Ray& r, double tmin, double tmax, const FogMarch& m,
               const std::function<void(double t, double density_length)>& step);

// ∫ density along the ray within [tmin, tmax] (constant stretches exactly,
// leaves at twice the step); it may stop early once past `enough`.
double fog_depth(const Node& n, const Ray& r, double tmin, double tmax, const FogMarch& m,
                 double enough);

}  // namespace boxwood

// OpenVDB grids as box hierarchies. vdb_import.cpp is the one
// translation unit that includes OpenVDB's headers; this header is plain.
#pragma once
#include <string>

#include "core/builder.h"
#include "core/vdb_leaf.h"

namespace boxwood {

struct VdbDefinition {
  // A .vdb file, or "builtin:vdb" (a level set made in code) or "builtin:fog"
  // (a density grid made from it).
  std::string file;
  std::string grid;  // the grid's name; empty: the file's only grid
  VdbAccuracy accuracy = VdbAccuracy::Box;
  double voxel = 0.02;  // builtin:vdb only: the voxel size (the shape is ~2 units across)
  uint32_t material = 0;
  bool fog = false;  // a density grid (a medium) rather than a level set
};

// A level set's tree mirrored as boxes: its root, internal nodes and leaves
// (leaves deferred, kExpanderVdb), in the grid's world frame (its transform
// maps index space there). Throws std::invalid_argument with a one-line
// message for a file that is not VDB, a missing grid, a value type other than
// float or double, a fog volume, or a transform that is not affine.
Part add_vdb_level_set(GraphBuilder& builder, const VdbDefinition& def);

// A fog volume (def.fog): a float or double density grid whose leaves become
// terminal fog bricks (core/vdb_fog.h), marched by the rays that pierce them;
// active tiles are split into leaves first. Throws like add_vdb_level_set, and
// for a level set given as fog.
Part add_vdb_fog(GraphBuilder& builder, const VdbDefinition& def);

// Either, by def.fog.
Part add_vdb(GraphBuilder& builder, const VdbDefinition& def);

// Writes builtin:vdb's level set (grid "surface") at voxel size `voxel` to a
// .vdb file, for vdb_render and benchmarks.
void write_builtin_vdb(const std::string& path, double voxel);

}  // namespace boxwood

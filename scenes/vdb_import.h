// OpenVDB grids as box hierarchies. A grid is read from its file by
// scenes/vdb_file.h, which needs no OpenVDB; only the built-in grids are made
// with OpenVDB's tools, in vdb_import.cpp, the one translation unit that
// includes its headers (this header is plain).
#pragma once
#include <string>

#include "core/builder.h"
#include "core/vdb_surface.h"
#include "scenes/vdb_file.h"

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

// The grid's tree as boxes, in the grid's world frame (its transform maps
// index space there): its root and level-2 nodes as groups, each level-1 node
// a deferred node (expanded, from the file, only when a ray pierces it) into a
// block of its leaves (core/vdb_surface.h, core/vdb_fog.h). A streaming build
// (a store) makes the blocks at once instead, so the store holds the samples
// and needs no file. Throws std::invalid_argument with a one-line message for a
// file that is not VDB or is damaged, a missing grid, a value type other than
// float or double, a fog volume given as a level set (or the reverse), a
// transform that is not affine, or a grid with nothing in it.
Part add_vdb(GraphBuilder& builder, const VdbDefinition& def);
// The same from bytes already at hand (def.file is then unused): their name
// is what the deferred nodes read again, so bytes in memory can be expanded
// only in this process (they stay registered while it runs).
Part add_vdb_bytes(GraphBuilder& builder, const VdbDefinition& def,
                   std::shared_ptr<const VdbBytes> bytes);

// The bytes of a built-in grid (`file` "builtin:vdb" or "builtin:fog", at
// voxel size `voxel`) as OpenVDB writes them to a stream. Throws
// std::invalid_argument for a voxel size out of range.
std::string builtin_vdb_bytes(const std::string& file, double voxel);

// Writes builtin:vdb's level set (grid "surface") at voxel size `voxel` to a
// .vdb file, for vdb_render and benchmarks; `fog`: builtin:fog's density
// (grid "density"), `compression` OpenVDB's flags (-1: its default).
void write_builtin_vdb(const std::string& path, double voxel, bool fog = false,
                       int compression = -1);

}  // namespace boxwood

// A MeshFile → boxes: each face becomes flat terminals (mesh_faces), repeated
// pieces are found and stored once (auto_share), and the terminals and pieces
// are partitioned into an oriented hierarchy (auto_hierarchy). The file's node
// tree becomes groups with its transforms; a mesh drawn by several nodes is
// built once.
#pragma once
#include <cstdint>
#include <span>

#include "scenes/auto_hierarchy.h"
#include "scenes/auto_share.h"
#include "scenes/mesh.h"

namespace boxwood {

struct MeshOptions {
  HierarchyOptions hierarchy;
  bool share = true;  // find repeated pieces and subtrees
  ShareOptions sharing;
};

struct MeshStats {
  uint64_t faces = 0;         // faces in the file's shown meshes
  uint64_t terminals = 0;     // flat boxes built (each stored once)
  uint64_t polygons = 0;      // faces of more than 3 corners kept whole
  uint64_t triangulated = 0;  // non-planar or non-convex faces cut into triangles
  uint64_t degenerate = 0;    // faces without area, dropped
  uint64_t pieces = 0;        // connected pieces considered for sharing
  uint64_t copies = 0;        // pieces and subtrees found to repeat another
  uint64_t merged = 0;        // nodes not stored again thanks to those
};

// Builds the file's shown nodes into `graph` through `builder` (which must
// write to it). `materials` maps the file's materials to the scene's; faces
// without one get `fallback`. Throws MeshError when nothing with area is left.
Placed build_mesh(MemoryGraph& graph, GraphBuilder& builder, const MeshFile& file,
                  std::span<const uint32_t> materials, uint32_t fallback, const MeshOptions& o,
                  MeshStats* stats, const std::string& origin);

}  // namespace boxwood

// The scene format's "mesh" definition (scenes/README.md, 'mesh'): reads the
// file it names (.obj, .gltf or .glb), maps its materials and builds it
// (read_mesh, in the definition table). This header: reading a mesh file by
// its name.
#pragma once
#include <string>

#include "scenes/mesh_build.h"

namespace boxwood {

// The file's format by its name: read_obj or read_gltf. Throws MeshError.
MeshFile read_mesh_file(const std::string& path);

}  // namespace boxwood

// glTF 2.0 (.gltf with its buffers, or binary .glb) → MeshFile, through
// tinygltf. Each glTF mesh becomes one Mesh (its triangle primitives joined),
// each node a MeshNode with its transform, so the file's instancing (several
// nodes drawing one mesh) and its node tree carry over to the box graph.
// Points and lines draw no surface and are skipped; textures are ignored.
#pragma once
#include <string>

#include "scenes/mesh.h"

namespace boxwood {

// Throws MeshError naming the file for unreadable or malformed files, missing
// buffers, accessors out of their buffers and unsupported encodings.
// The document is first checked against the glTF 2.0 schema's rules for what
// is read (offsets, strides, indices, types): tinygltf lets many through.
MeshFile read_gltf(const std::string& path);
// The same for a file's bytes (.gltf text or .glb; buffers beside `path`).
MeshFile read_gltf_bytes(const std::string& bytes, const std::string& path);

}  // namespace boxwood

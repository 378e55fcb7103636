// Wavefront OBJ (+ MTL) → MeshFile, through tinyobjloader. Polygons are kept
// as they are (no triangulation here); lines, points and textures are ignored.
#pragma once
#include <string>

#include "scenes/mesh.h"

namespace boxwood {

// The whole file as one mesh under one root node. Throws MeshError with the
// file and line for malformed statements, out-of-range indices, non-finite
// numbers, missing material files and unknown material names.
MeshFile read_obj(const std::string& path);
// The same for a file's text (material files are found beside `path`).
MeshFile read_obj_text(const std::string& text, const std::string& path);

}  // namespace boxwood

// What a mesh file holds before it becomes boxes: polygons over indexed
// vertices, grouped into meshes that a tree of nodes places (glTF), or one
// mesh at the origin (OBJ). The readers fill it; mesh_build turns it into a
// hierarchy. Nothing here knows a file format.
#pragma once
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/affine.h"
#include "core/material.h"

namespace boxwood {

constexpr uint32_t kNoIndex = ~uint32_t{0};

// A file that cannot be read or is malformed; the message names the file and,
// where it can, the line or the element.
struct MeshError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Mesh {
  std::string name;
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;  // empty when the file has none
  // Face f has face_sizes[f] corners, stored consecutively in corners (a
  // position index each) and corner_normals (a normal index, or kNoIndex).
  std::vector<uint32_t> face_sizes;
  std::vector<uint32_t> corners;
  std::vector<uint32_t> corner_normals;
  std::vector<uint32_t> face_materials;  // index into MeshFile::materials, or kNoIndex

  size_t face_count() const { return face_sizes.size(); }
};

struct MeshNode {
  std::string name;
  Affine local;              // this node's frame → its parent's
  uint32_t mesh = kNoIndex;  // the mesh drawn in this node's frame, if any
  std::vector<uint32_t> children;
};

struct MeshFile {
  std::vector<Mesh> meshes;
  std::vector<Material> materials;  // Material::name is the file's name for it
  std::vector<MeshNode> nodes;
  std::vector<uint32_t> roots;  // the nodes of the scene shown
};

// Checks what every reader must guarantee, so building never trusts a file:
// indices in range, finite coordinates and transforms, a node forest without
// cycles. Throws MeshError naming `origin`.
void validate_mesh_file(const MeshFile& file, const std::string& origin);

}  // namespace boxwood

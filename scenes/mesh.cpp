#include "scenes/mesh.h"

#include <cmath>

namespace boxwood {

namespace {

void check_mesh(const MeshFile& file, const Mesh& m, const std::string& where) {
  for (size_t i = 0; i < m.positions.size(); ++i)
    if (!is_finite(m.positions[i]))
      throw MeshError(where + ": vertex " + std::to_string(i + 1) +
                      " has a NaN or infinite coordinate");
  for (size_t i = 0; i < m.normals.size(); ++i)
    if (!is_finite(m.normals[i]))
      throw MeshError(where + ": normal " + std::to_string(i + 1) +
                      " has a NaN or infinite coordinate");
  size_t corners = 0;
  for (uint32_t s : m.face_sizes) {
    if (s < 3) throw MeshError(where + ": a face has fewer than 3 corners");
    corners += s;
  }
  if (corners != m.corners.size() || corners != m.corner_normals.size() ||
      m.face_materials.size() != m.face_sizes.size())
    throw MeshError(where + ": inconsistent face arrays");
  for (uint32_t c : m.corners)
    if (c >= m.positions.size())
      throw MeshError(where + ": a face refers to vertex " + std::to_string(c + 1) + " of " +
                      std::to_string(m.positions.size()));
  for (uint32_t n : m.corner_normals)
    if (n != kNoIndex && n >= m.normals.size())
      throw MeshError(where + ": a face refers to normal " + std::to_string(n + 1) + " of " +
                      std::to_string(m.normals.size()));
  for (uint32_t mat : m.face_materials)
    if (mat != kNoIndex && mat >= file.materials.size())
      throw MeshError(where + ": a face refers to a missing material");
}

}  // namespace

void validate_mesh_file(const MeshFile& file, const std::string& origin) {
  for (size_t i = 0; i < file.meshes.size(); ++i)
    check_mesh(file, file.meshes[i], origin + ": mesh " + std::to_string(i));
  for (size_t i = 0; i < file.nodes.size(); ++i) {
    const MeshNode& n = file.nodes[i];
    std::string where = origin + ": node " + std::to_string(i);
    if (!n.local.is_finite() || !n.local.inverse())
      throw MeshError(where + ": its transform is not finite or singular");
    if (n.mesh != kNoIndex && n.mesh >= file.meshes.size())
      throw MeshError(where + ": refers to a missing mesh");
    for (uint32_t c : n.children)
      if (c >= file.nodes.size()) throw MeshError(where + ": refers to a missing child node");
  }
  // Every node reachable from the roots at most once: a forest, so no cycle
  // and no node with two parents (glTF forbids both).
  std::vector<char> seen(file.nodes.size(), 0);
  std::vector<uint32_t> stack;
  for (uint32_t r : file.roots) {
    if (r >= file.nodes.size()) throw MeshError(origin + ": a root refers to a missing node");
    stack.push_back(r);
  }
  while (!stack.empty()) {
    uint32_t n = stack.back();
    stack.pop_back();
    if (seen[n])
      throw MeshError(origin + ": node " + std::to_string(n) +
                      " is reached twice (a cycle, or two parents)");
    seen[n] = 1;
    for (uint32_t c : file.nodes[n].children) stack.push_back(c);
  }
  if (file.roots.empty()) throw MeshError(origin + ": the file shows no nodes");
}

}  // namespace boxwood

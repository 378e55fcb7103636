// The scene format's "mesh" definition (scenes/README.md, 'mesh'): reads the
// file it names (.obj, .gltf or .glb), maps its materials and builds it.
#pragma once
#include <functional>
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "scenes/mesh_build.h"

namespace boxwood {

struct MeshContext {
  MemoryGraph& graph;
  GraphBuilder& builder;  // writes to graph
  std::string base_dir;   // where a relative "file" is found
  // The scene's material of this name (the caller fails on an unknown name).
  std::function<uint32_t(const std::string& name)> scene_material;
  // Adds `m` under `name` unless the scene has a material of that name.
  std::function<uint32_t(const std::string& name, const Material& m)> add_material;
};

// Throws std::invalid_argument ("key: reason") for a bad definition and for
// files that cannot be read or are malformed.
Part build_mesh_definition(const nlohmann::json& def, MeshContext& ctx, MeshStats* stats);

// The file's format by its name: read_obj or read_gltf.
MeshFile read_mesh_file(const std::string& path);

}  // namespace boxwood

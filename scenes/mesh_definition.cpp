#include "scenes/mesh_definition.h"

#include <algorithm>
#include <cctype>

#include "base/paths.h"
#include "scenes/definition_types.h"
#include "scenes/mesh_gltf.h"
#include "scenes/mesh_obj.h"

namespace boxwood {

namespace {

MeshOptions options(SceneReader& r, const Json& def, const std::string& w) {
  MeshOptions o;
  if (def.contains("hierarchy")) {
    std::string wh = w + ".hierarchy";
    const Json& h = r.object(def["hierarchy"], wh);
    r.only_keys(h, wh, {"branching", "leaf", "oriented"});
    o.hierarchy.branching = r.integer_or(h, "branching", o.hierarchy.branching, 2, 64, wh);
    o.hierarchy.leaf = r.integer_or(h, "leaf", o.hierarchy.leaf, 1, 64, wh);
    o.hierarchy.oriented = r.boolean_or(h, "oriented", o.hierarchy.oriented, wh);
  }
  if (def.contains("share")) {
    std::string ws = w + ".share";
    const Json& s = def["share"];
    if (s.is_boolean()) {
      o.share = s.get<bool>();
    } else {
      r.only_keys(r.object(s, ws), ws, {"tolerance"});
      double t = r.number_or(s, "tolerance", o.sharing.tolerance, ws);
      if (!(t >= 0 && t <= 1e-2)) r.fail(ws + ".tolerance", "must be a number from 0 to 0.01");
      o.sharing.tolerance = t;
    }
  }
  return o;
}

bool ends_with(const std::string& s, const std::string& tail) {
  if (s.size() < tail.size()) return false;
  for (size_t i = 0; i < tail.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[s.size() - tail.size() + i])) != tail[i])
      return false;
  return true;
}

}  // namespace

MeshFile read_mesh_file(const std::string& path) {
  if (ends_with(path, ".obj")) return read_obj(path);
  if (ends_with(path, ".gltf") || ends_with(path, ".glb")) return read_gltf(path);
  throw MeshError(path + ": unknown mesh format (use .obj, .gltf or .glb)");
}

Part read_mesh(SceneReader& r, const Json& def, const std::string& w) {
  r.only_keys(def, w, {"type", "file", "material", "materials", "hierarchy", "share"});
  std::string file = r.string(
      r.required(def, "file", w, "a mesh needs \"file\" (.obj, .gltf or .glb)"), w + ".file");
  if (file.empty()) r.fail(w + ".file", "is empty");
  MeshOptions o = options(r, def, w);
  // The file's materials: all replaced by "material", each by "materials",
  // or else converted and added as "<file>:<name>".
  uint32_t fallback = r.material_of(def, w);
  const Json* renamed = nullptr;
  if (def.contains("materials")) renamed = &r.object(def["materials"], w + ".materials");
  try {
    MeshFile mesh = read_mesh_file(r.file_path(file));
    if (renamed)
      for (auto it = renamed->begin(); it != renamed->end(); ++it)
        if (std::none_of(mesh.materials.begin(), mesh.materials.end(),
                         [&](const Material& m) { return m.name == it.key(); }))
          r.fail(w + ".materials." + it.key(), "the file has no material of that name");
    std::vector<uint32_t> map;
    for (const Material& m : mesh.materials) {
      std::string wm = w + ".materials." + m.name;
      if (def.contains("material"))
        map.push_back(fallback);
      else if (renamed && renamed->contains(m.name))
        map.push_back(r.material(r.string((*renamed)[m.name], wm), wm));
      else
        map.push_back(r.generated_material(base_of(file) + ":" + m.name, m));
    }
    MeshStats stats;
    Placed p = build_mesh(r.graph(), r.builder(), mesh, map, fallback, o, &stats, file);
    r.count_merged(stats.merged);
    // A definition is a Part: fold the placement into its frame.
    auto inv = p.place.inverse();
    if (!inv) throw MeshError(file + ": the file's transforms are singular");
    p.part.def_to_node = compose(p.part.def_to_node, *inv);
    return p.part;
  } catch (const MeshError& e) {
    r.fail(w, e.what());
  }
}

}  // namespace boxwood

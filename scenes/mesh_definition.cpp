#include "scenes/mesh_definition.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "base/paths.h"
#include "scenes/mesh_gltf.h"
#include "scenes/mesh_obj.h"

namespace boxwood {

using nlohmann::json;

namespace {

[[noreturn]] void bad(const std::string& where, const std::string& what) {
  throw std::invalid_argument(where + ": " + what);
}

void only(const json& j, const std::string& where, std::initializer_list<const char*> keys) {
  if (!j.is_object()) bad(where, "expected an object");
  for (auto it = j.begin(); it != j.end(); ++it)
    if (std::find_if(keys.begin(), keys.end(), [&](const char* k) { return it.key() == k; }) ==
        keys.end())
      bad(where, "unknown key '" + it.key() + "'");
}

int integer(const json& j, const char* key, int fallback, int lo, int hi, const std::string& w) {
  if (!j.contains(key)) return fallback;
  const json& v = j[key];
  if (!v.is_number() || v.get<double>() != std::floor(v.get<double>()) || v.get<double>() < lo ||
      v.get<double>() > hi)
    bad(w + "." + key,
        "must be an integer from " + std::to_string(lo) + " to " + std::to_string(hi));
  return v.get<int>();
}

bool boolean(const json& j, const char* key, bool fallback, const std::string& w) {
  if (!j.contains(key)) return fallback;
  if (!j[key].is_boolean()) bad(w + "." + key, "expected true or false");
  return j[key].get<bool>();
}

std::string text(const json& j, const std::string& w) {
  if (!j.is_string()) bad(w, "expected a string");
  return j.get<std::string>();
}

MeshOptions options(const json& def) {
  MeshOptions o;
  if (def.contains("hierarchy")) {
    const json& h = def["hierarchy"];
    only(h, "hierarchy", {"branching", "leaf", "oriented"});
    o.hierarchy.branching = integer(h, "branching", o.hierarchy.branching, 2, 64, "hierarchy");
    o.hierarchy.leaf = integer(h, "leaf", o.hierarchy.leaf, 1, 64, "hierarchy");
    o.hierarchy.oriented = boolean(h, "oriented", o.hierarchy.oriented, "hierarchy");
  }
  if (def.contains("share")) {
    const json& s = def["share"];
    if (s.is_boolean()) {
      o.share = s.get<bool>();
    } else {
      only(s, "share", {"tolerance"});
      if (s.contains("tolerance")) {
        const json& t = s["tolerance"];
        if (!t.is_number() || !(t.get<double>() >= 0 && t.get<double>() <= 1e-2))
          bad("share.tolerance", "must be a number from 0 to 0.01");
        o.sharing.tolerance = t.get<double>();
      }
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

Part build_mesh_definition(const json& def, MeshContext& ctx, MeshStats* stats) {
  only(def, "definition", {"type", "file", "material", "materials", "hierarchy", "share"});
  if (!def.contains("file")) bad("file", "a mesh needs \"file\" (.obj, .gltf or .glb)");
  std::string file = text(def["file"], "file");
  if (file.empty()) bad("file", "is empty");
  MeshOptions o = options(def);
  std::string path = path_in(ctx.base_dir, file);
  try {
    MeshFile mesh = read_mesh_file(path);
    // The file's materials: all replaced by "material", each by "materials",
    // or else converted and added as "<file>:<name>".
    std::vector<uint32_t> map;
    uint32_t fallback = 0;
    if (def.contains("material")) fallback = ctx.scene_material(text(def["material"], "material"));
    if (def.contains("materials")) {
      if (!def["materials"].is_object()) bad("materials", "expected an object");
      for (auto it = def["materials"].begin(); it != def["materials"].end(); ++it)
        if (std::none_of(mesh.materials.begin(), mesh.materials.end(),
                         [&](const Material& m) { return m.name == it.key(); }))
          bad("materials." + it.key(), "the file has no material of that name");
    }
    for (const Material& m : mesh.materials) {
      if (def.contains("material")) {
        map.push_back(fallback);
      } else if (def.contains("materials") && def["materials"].contains(m.name)) {
        map.push_back(ctx.scene_material(text(def["materials"][m.name], "materials." + m.name)));
      } else {
        map.push_back(ctx.add_material(base_of(file) + ":" + m.name, m));
      }
    }
    Placed p = build_mesh(ctx.graph, ctx.builder, mesh, map, fallback, o, stats, file);
    // A definition is a Part: fold the placement into its frame.
    auto inv = p.place.inverse();
    if (!inv) throw MeshError(file + ": the file's transforms are singular");
    p.part.def_to_node = compose(p.part.def_to_node, *inv);
    return p.part;
  } catch (const MeshError& e) {
    throw std::invalid_argument(e.what());
  }
}

}  // namespace boxwood

// The scene format's "vdb" definition (scenes/README.md, 'vdb'): an OpenVDB
// level set or fog volume. The grid itself is read by scenes/vdb_mirror.cpp
// (through scenes/vdb_file.h, without OpenVDB).
#include "scenes/definition_types.h"
#include "scenes/vdb_import.h"

namespace boxwood {

Part read_vdb(SceneReader& r, const Json& def, const std::string& w) {
  r.only_keys(def, w, {"type", "file", "grid", "material", "accuracy", "voxel", "fog"});
  VdbDefinition v;
  v.file = r.string(r.required(def, "file", w, "a vdb definition needs \"file\" (a .vdb file)"),
                    w + ".file");
  bool builtin = v.file == "builtin:vdb" || v.file == "builtin:fog";
  if (!builtin) v.file = r.file_path(v.file);
  if (def.contains("grid")) v.grid = r.string(def["grid"], w + ".grid");
  if (def.contains("accuracy")) {
    std::string a = r.string(def["accuracy"], w + ".accuracy");
    if (a != "box" && a != "refined") r.fail(w + ".accuracy", "expected \"box\" or \"refined\"");
    v.accuracy = a == "box" ? VdbAccuracy::Box : VdbAccuracy::Refined;
  }
  if (def.contains("voxel") && !builtin)
    r.fail(w + ".voxel", "only a builtin grid takes a voxel size (a file has its own)");
  v.voxel = r.number_or(def, "voxel", v.voxel, w);
  v.material = r.material_of(def, w);
  v.fog = r.boolean_or(def, "fog", false, w);
  if (v.fog && !(r.material_at(v.material).extinction > 0))
    r.fail(w + ".material", "a fog needs a material with \"extinction\" > 0");
  return add_vdb(r.builder(), v);
}

}  // namespace boxwood

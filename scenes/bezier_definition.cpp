// The scene format's "bezier" definition: bicubic patches from a .bpt file
// (scenes/bpt.h), each a deferred node subdivided where rays pierce it
// (core/patch_expander.h), under a hierarchy of boxes (scenes/patch_set.h).
#include "scenes/bpt.h"
#include "scenes/definition_types.h"
#include "scenes/patch_set.h"
#include "scenes/teapot_data.h"

namespace boxwood {

Part read_bezier(SceneReader& r, const Json& def, const std::string& w) {
  r.only_keys(def, w, {"type", "file", "material"});
  std::string file = r.string(
      r.required(def, "file", w, "a bezier definition needs \"file\" (a .bpt file)"), w + ".file");
  auto patches = file == "builtin:teapot" ? parse_bpt(kTeapotBpt, "builtin:teapot")
                                          : read_bpt_file(r.file_path(file));
  return add_patch_set(r.builder(), patches, r.material_of(def, w));
}

}  // namespace boxwood

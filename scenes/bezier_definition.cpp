// The scene format's "bezier" definition: bicubic patches from a .bpt file
// (scenes/bpt.h), each a deferred node subdivided where rays pierce it
// (core/patch_expander.h).
#include <vector>

#include "core/patch_expander.h"
#include "scenes/bpt.h"
#include "scenes/definition_types.h"
#include "scenes/teapot_data.h"

namespace boxwood {

Part read_bezier(SceneReader& r, const Json& def, const std::string& w) {
  r.only_keys(def, w, {"type", "file", "material"});
  std::string file = r.string(
      r.required(def, "file", w, "a bezier definition needs \"file\" (a .bpt file)"), w + ".file");
  auto patches = file == "builtin:teapot" ? parse_bpt(kTeapotBpt, "builtin:teapot")
                                          : read_bpt_file(r.file_path(file));
  register_patch_expander();
  uint32_t m = r.material_of(def, w);
  std::vector<Placed> placed;
  for (const BezierPatch& b : patches) placed.push_back({add_patch(r.builder(), b, m), {}});
  return r.builder().group(placed);
}

}  // namespace boxwood

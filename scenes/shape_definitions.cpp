// The scene format's plain shapes: group, box, rect and polygon
// (scenes/README.md, "Definitions"), built by GraphBuilder.
#include <vector>

#include "scenes/definition_types.h"

namespace boxwood {

Part read_group(SceneReader& r, const Json& def, const std::string& w) {
  r.only_keys(def, w, {"type", "children"});
  const Json& kids =
      r.array(r.required(def, "children", w, "a group needs \"children\""), w + ".children");
  if (kids.empty()) r.fail(w + ".children", "a group needs at least one child");
  std::vector<Placed> placed;
  for (size_t i = 0; i < kids.size(); ++i) {
    std::string wi = w + ".children[" + std::to_string(i) + "]";
    Part child = r.reference(kids[i], wi);
    placed.push_back({child, r.transform(kids[i], wi)});
  }
  return r.builder().group(placed);
}

Part read_box(SceneReader& r, const Json& def, const std::string& w) {
  r.only_keys(def, w, {"type", "size", "material"});
  Vec3 size = r.vec3(r.required(def, "size", w, "a box needs \"size\""), w + ".size");
  return r.builder().cuboid(size, r.material_of(def, w));
}

Part read_rect(SceneReader& r, const Json& def, const std::string& w) {
  r.only_keys(def, w, {"type", "size", "material"});
  const Json& s = def.contains("size") ? def["size"] : Json();
  if (!s.is_array() || s.size() != 2) r.fail(w + ".size", "expected [width, height]");
  return r.builder().rect(r.number(s[0], w + ".size[0]"), r.number(s[1], w + ".size[1]"),
                          r.material_of(def, w));
}

Part read_polygon(SceneReader& r, const Json& def, const std::string& w) {
  r.only_keys(def, w, {"type", "points", "material"});
  const Json& pts =
      r.array(r.required(def, "points", w, "a polygon needs \"points\""), w + ".points");
  std::vector<Vec3> v;
  for (size_t i = 0; i < pts.size(); ++i)
    v.push_back(r.vec3(pts[i], w + ".points[" + std::to_string(i) + "]"));
  return r.builder().polygon(v, r.material_of(def, w));
}

}  // namespace boxwood

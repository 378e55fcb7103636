// The scene format's "tree" definition: a procedural tree whose branches are
// generated only where rays reach them (core/tree_expander.h).
#include <cmath>

#include "core/tree_expander.h"
#include "scenes/definition_types.h"

namespace boxwood {

Part read_tree(SceneReader& r, const Json& def, const std::string& w) {
  r.only_keys(def, w, {"type", "seed", "depth", "bark", "leaf"});
  TreeParams t;
  t.depth = r.integer_or(def, "depth", t.depth, 0, 10, w);
  double seed = r.number_or(def, "seed", t.seed, w);
  if (seed < 0 || seed > 1e9 || seed != std::floor(seed))
    r.fail(w + ".seed", "must be a whole number from 0 to 10^9");
  t.seed = static_cast<uint32_t>(seed);
  auto named = [&](const char* key) {
    std::string wk = w + "." + key;
    return def.contains(key) ? r.material(r.string(def[key], wk), wk) : 0u;
  };
  t.bark = named("bark");
  t.leaf = named("leaf");
  register_tree_expander();
  return add_tree(r.builder(), t);
}

}  // namespace boxwood

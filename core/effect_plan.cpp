#include "core/effect_plan.h"

#include <algorithm>

namespace boxwood {

EffectPlan plan_effects(const Scene& scene) {
  auto any_material = [&](auto pred) {
    return std::any_of(scene.materials.begin(), scene.materials.end(), pred);
  };
  EffectPlan p;
  p.shadows = scene.effects.shadows && std::any_of(scene.lights.begin(), scene.lights.end(),
                                                   [](const Light& l) { return l.shadows; });
  p.reflection =
      scene.effects.reflection && any_material([](const Material& m) { return m.reflect > 0; });
  p.refraction =
      scene.effects.refraction && any_material([](const Material& m) { return m.transmit > 0; });
  p.volumes =
      scene.effects.volumes && any_material([](const Material& m) { return m.extinction > 0; });
  p.max_depth = (p.reflection || p.refraction) ? std::max(0, scene.effects.max_depth) : 0;
  return p;
}

}  // namespace boxwood

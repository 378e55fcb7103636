// Which secondary rays a render traces: what the scene asks for, narrowed to
// what its lights and materials use. An effect left out costs nothing: its rays
// are never generated (rays.<type> in the stats stays 0).
#pragma once
#include "core/scene.h"

namespace boxwood {

struct EffectPlan {
  bool shadows = false;     // asked for, and some light casts shadows
  bool reflection = false;  // asked for, and some material has k_r > 0
  bool refraction = false;  // asked for, and some material has k_t > 0
  int max_depth = 0;        // recursion limit for reflection and refraction
  bool volumes = false;     // asked for, and some material is a medium (extinction > 0)
};

EffectPlan plan_effects(const Scene& scene);

}  // namespace boxwood

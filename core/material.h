// Whitted's surface description.
#pragma once
#include <string>

#include "core/vec.h"

namespace boxwood {

struct Material {
  std::string name = "default";
  Color diffuse{0.8, 0.8, 0.8};
  double ambient = 1.0;     // k_a: fraction of the scene's ambient light
  double specular = 0.0;    // k_s of the Phong highlight
  double shininess = 32.0;  // Phong exponent
  double reflect = 0.0;     // k_r: mirror reflection
  double transmit = 0.0;    // k_t: refraction
  double ior = 1.5;         // index of refraction for transmission
  // A medium (fog volumes): extinction per world unit at density 1; light is
  // scattered with albedo `diffuse`. 0: a surface material.
  double extinction = 0.0;
};

enum class LightKind { Point, Directional };

struct Light {
  LightKind kind = LightKind::Point;
  Vec3 position;             // point lights
  Vec3 direction{0, 0, -1};  // directional lights: the direction light travels
  Color color{1, 1, 1};
  bool shadows = true;  // whether this light casts shadows
};

}  // namespace boxwood

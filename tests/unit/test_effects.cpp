// The effect plan: an effect the scene does not ask for, or that no light or
// material uses, traces no rays of its type; one that is used does.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/effect_plan.h"
#include "core/render.h"
#include "scenes/scene_json.h"

namespace boxwood {
namespace {

using nlohmann::json;

// A cube on a ground plane under a point light, seen from above a corner.
Scene cube_scene(const std::string& ground, const std::string& cube, json effects,
                 bool light_shadows = true) {
  json doc = {
      {"materials",
       {{"matte", {{"diffuse", {0.7, 0.7, 0.7}}}},
        {"mirror", {{"diffuse", {0.2, 0.2, 0.2}}, {"reflect", 0.6}}},
        {"glass", {{"diffuse", {0.1, 0.1, 0.1}}, {"transmit", 0.8}, {"ior", 1.5}}}}},
      {"definitions",
       {{"ground", {{"type", "rect"}, {"size", {20, 20}}, {"material", ground}}},
        {"cube", {{"type", "box"}, {"size", {2, 2, 2}}, {"material", cube}}}}},
      {"root", json::array({{{"ref", "ground"}},
                            {{"ref", "cube"}, {"transform", {{{"translate", {0, 0, 1.2}}}}}}})},
      {"lights",
       json::array({{{"type", "point"}, {"position", {-5, 7, 9}}, {"shadows", light_shadows}}})},
      {"views", {{"corner", {{"eye", {7, -9, 6}}, {"look", {0, 0, 0.8}}, {"fov", 50}}}}},
      {"effects", effects},
  };
  return load_scene_text(doc.dump(), "inline", ".");
}

RenderResult render_small(const Scene& s) {
  RenderSettings rs;
  rs.width = 64;
  rs.height = 48;
  return render(s, s.views.front(), rs);
}

uint64_t rays(const RenderResult& r, RayType t) {
  return r.counters.rays[static_cast<int>(t)];
}
uint64_t tests(const RenderResult& r, RayType t) {
  return r.counters.box_tests[static_cast<int>(t)];
}

TEST(EffectPlan, ShadowsOffTracesNoShadowRays) {
  RenderResult r = render_small(cube_scene("matte", "matte", json::object()));
  EXPECT_EQ(rays(r, RayType::Primary), 64u * 48u);
  EXPECT_EQ(rays(r, RayType::Shadow), 0u);
  EXPECT_EQ(tests(r, RayType::Shadow), 0u);
}

TEST(EffectPlan, ShadowsAskedForButNoLightCastsThem) {
  RenderResult r =
      render_small(cube_scene("matte", "matte", {{"shadows", true}}, /*light_shadows=*/false));
  EXPECT_EQ(rays(r, RayType::Shadow), 0u);
}

TEST(EffectPlan, ShadowsOnTraceShadowRaysAndDarkenTheGround) {
  Scene lit = cube_scene("matte", "matte", json::object());
  Scene shadowed = cube_scene("matte", "matte", {{"shadows", true}});
  RenderResult a = render_small(lit), b = render_small(shadowed);
  EXPECT_GT(rays(b, RayType::Shadow), 1000u);
  double sum_a = 0, sum_b = 0;
  for (size_t i = 0; i < a.image.rgb.size(); ++i) {
    sum_a += a.image.rgb[i];
    sum_b += b.image.rgb[i];
  }
  EXPECT_LT(sum_b, sum_a * 0.99);  // the cube casts a visible shadow
}

TEST(EffectPlan, ReflectionAskedForWithoutReflectiveMaterialTracesNothing) {
  RenderResult r =
      render_small(cube_scene("matte", "matte", {{"reflection", true}, {"refraction", true}}));
  EXPECT_EQ(rays(r, RayType::Reflection), 0u);
  EXPECT_EQ(rays(r, RayType::Refraction), 0u);
  EXPECT_EQ(tests(r, RayType::Reflection), 0u);
}

TEST(EffectPlan, ReflectiveMaterialWithoutTheEffectTracesNothing) {
  RenderResult r = render_small(cube_scene("mirror", "glass", json::object()));
  EXPECT_EQ(rays(r, RayType::Reflection), 0u);
  EXPECT_EQ(rays(r, RayType::Refraction), 0u);
}

TEST(EffectPlan, EffectsInUseTraceTheirRays) {
  RenderResult r = render_small(cube_scene(
      "mirror", "glass", {{"shadows", true}, {"reflection", true}, {"refraction", true}}));
  EXPECT_GT(rays(r, RayType::Shadow), 0u);
  EXPECT_GT(rays(r, RayType::Reflection), 0u);
  EXPECT_GT(rays(r, RayType::Refraction), 0u);
  EXPECT_GT(tests(r, RayType::Reflection), 0u);
  EXPECT_GT(tests(r, RayType::Refraction), 0u);
}

TEST(EffectPlan, ZeroRecursionDepthTracesNoSecondaryRays) {
  RenderResult r = render_small(cube_scene(
      "mirror", "glass", {{"reflection", true}, {"refraction", true}, {"max_depth", 0}}));
  EXPECT_EQ(rays(r, RayType::Reflection), 0u);
  EXPECT_EQ(rays(r, RayType::Refraction), 0u);
}

TEST(EffectPlan, PlanIsWhatIsAskedForAndUsed) {
  Scene s = cube_scene("mirror", "matte",
                       {{"shadows", true}, {"reflection", true}, {"refraction", true}});
  for (Material& m : s.materials)
    if (m.name == "glass") m.transmit = 0;  // now nothing transmits
  EffectPlan p = plan_effects(s);
  EXPECT_TRUE(p.shadows);
  EXPECT_TRUE(p.reflection);
  EXPECT_FALSE(p.refraction);  // asked for, but nothing transmits
  EXPECT_EQ(p.max_depth, 5);
  s.lights.clear();
  EXPECT_FALSE(plan_effects(s).shadows);  // no light, no shadow
}

}  // namespace
}  // namespace boxwood

// Whitted's illumination model: ambient + Σ lights (diffuse + Phong specular,
// each shadowed) + k_r · reflected + k_t · refracted, to the plan's depth.
#pragma once
#include "core/effect_plan.h"
#include "core/trace.h"

namespace boxwood {

class Shader {
 public:
  Shader(const Scene& scene, const EffectPlan& plan, TraceCounters& counters)
      : scene_(scene), plan_(plan), tracer_(scene, counters) {
    tracer_.set_volumes(plan.volumes, scene.effects.volume_step, scene.effects.volume_cutoff);
  }

  // Light arriving along -ray.d (ray.d of unit length).
  Color radiance(const Ray& ray, const Footprint& fp) {
    return trace(RayType::Primary, ray, fp, 0, 0);
  }
  // How much of the last radiance() ray met a surface: 0 or 1, or a clipped
  // node's coverage. Silhouettes are compared by it.
  double last_coverage() const { return coverage_; }
  // After each tile (core/trace.h).
  void end_tile() { tracer_.end_tile(); }

 private:
  Color trace(RayType type, const Ray& ray, const Footprint& fp, int depth, uint64_t exclude);
  // The surface's light (or the background), and the media's steps in front.
  Color trace_surface(RayType type, const Ray& ray, const Footprint& fp, int depth,
                      uint64_t exclude, std::vector<VolumeStep>* steps, double* hit_t);
  // `behind` seen through the media: absorbed, plus single scattering of the
  // ambient and of each light (shadowed through surfaces and media).
  Color through_media(const Ray& ray, std::vector<VolumeStep>& steps, double hit_t, Color behind,
                      const Footprint& fp);
  Color direct(const Material& m, Vec3 p, Vec3 n, Vec3 ng, Vec3 view, uint64_t surface,
               const Footprint& fp, double offset);

  const Scene& scene_;
  const EffectPlan& plan_;
  Tracer tracer_;
  double coverage_ = 0;
};

// Mirror direction of d about n; Snell's refraction of unit d through unit n
// (n facing against d) with eta = n₁/n₂, false on total internal reflection.
Vec3 reflect(Vec3 d, Vec3 n);
bool refract(Vec3 d, Vec3 n, double eta, Vec3* out);

// How far a ray spawned at the world hit point p of a ray from o moves off the
// surface: a bound on the rounding error of p (tested in test_mesh_watertight).
double spawn_offset(Vec3 o, Vec3 p);

}  // namespace boxwood

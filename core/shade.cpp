#include "core/shade.h"

#include <algorithm>
#include <cmath>

namespace boxwood {

Vec3 reflect(Vec3 d, Vec3 n) {
  return d - n * (2 * dot(d, n));
}

bool refract(Vec3 d, Vec3 n, double eta, Vec3* out) {
  double cosi = -dot(d, n);
  double k = 1 - eta * eta * (1 - cosi * cosi);
  if (k < 0) return false;
  *out = normalize(d * eta + n * (eta * cosi - std::sqrt(k)));
  return true;
}

// A bound on the rounding error of the world hit point o + t·d. The origin
// surface itself is excluded by identity, so this only keeps neighbours
// sharing an edge away.
double spawn_offset(Vec3 o, Vec3 p) {
  return (max_component(abs(o)) + max_component(abs(p))) * gamma(16);
}

Color Shader::direct(const Material& m, Vec3 p, Vec3 n, Vec3 ng, Vec3 view, uint64_t surface,
                     const Footprint& fp, double offset) {
  Color c = scene_.ambient * m.diffuse * m.ambient;
  for (const Light& light : scene_.lights) {
    Vec3 l;
    double dist;
    if (light.kind == LightKind::Directional) {
      l = normalize(-light.direction);
      dist = kInfinity;
    } else {
      l = light.position - p;
      dist = length(l);
      if (dist == 0) continue;
      l = l / dist;
    }
    double ndotl = dot(n, l);
    if (ndotl <= 0 || dot(ng, l) <= 0) continue;  // the light is behind this side
    double visible = 1;
    if (plan_.shadows && light.shadows) {
      Ray sr{p + ng * offset, l};
      visible = tracer_.transmittance(RayType::Shadow, sr, 0, dist, fp, surface);
      if (visible == 0) continue;
    }
    Color lc = light.color * visible;
    c += lc * m.diffuse * ndotl;
    if (m.specular > 0) {
      double rv = dot(reflect(-l, n), view);
      if (rv > 0) c += lc * (m.specular * std::pow(rv, m.shininess));
    }
  }
  return c;
}

Color Shader::trace(RayType type, const Ray& ray, const Footprint& fp, int depth,
                    uint64_t exclude) {
  if (!plan_.volumes) return trace_surface(type, ray, fp, depth, exclude, nullptr, nullptr);
  std::vector<VolumeStep> steps;
  double hit_t;
  Color c = trace_surface(type, ray, fp, depth, exclude, &steps, &hit_t);
  return steps.empty() ? c : through_media(ray, steps, hit_t, c, fp);
}

Color Shader::through_media(const Ray& ray, std::vector<VolumeStep>& steps, double hit_t,
                            Color behind, const Footprint& fp) {
  // In order along the ray; equal t keep the search's (deterministic) order.
  std::stable_sort(steps.begin(), steps.end(),
                   [](const VolumeStep& a, const VolumeStep& b) { return a.t < b.t; });
  double through = 1;
  Color light_sum{0, 0, 0};
  for (const VolumeStep& st : steps) {
    // Past the cutoff what is left of the light behind no longer counts.
    if (st.t >= hit_t || through < scene_.effects.volume_cutoff) break;
    double absorbed = 1 - std::exp(-st.optical_depth);
    const Material& m = scene_.materials.at(st.material);
    Vec3 p = ray.at(st.t);
    Color in = scene_.ambient * m.ambient;
    for (const Light& light : scene_.lights) {
      bool point = light.kind == LightKind::Point;
      Vec3 l = point ? light.position - p : -light.direction;
      double dist = point ? length(l) : kInfinity;
      if (length(l) == 0) continue;
      double visible = 1;
      if (plan_.shadows && light.shadows)
        visible = tracer_.transmittance(RayType::Shadow, {p, normalize(l)}, 0, dist, fp, 0);
      in += light.color * visible;
    }
    light_sum += in * m.diffuse * (through * absorbed);
    through *= 1 - absorbed;
  }
  return light_sum + behind * through;
}

Color Shader::trace_surface(RayType type, const Ray& ray, const Footprint& fp, int depth,
                            uint64_t exclude, std::vector<VolumeStep>* steps, double* hit_t) {
  Hit h = tracer_.nearest(type, ray, 0, kInfinity, fp, exclude, steps);
  if (hit_t) *hit_t = h.t;
  if (depth == 0) coverage_ = !h.found() ? 0 : h.summary ? h.coverage : 1;
  if (!h.found()) return scene_.background;
  Vec3 p = ray.at(h.t);
  Vec3 view = -ray.d;
  // Shade the side the ray arrives on.
  bool entering = dot(ray.d, h.geom_normal) < 0;
  Vec3 ng = entering ? h.geom_normal : -h.geom_normal;
  Vec3 n = dot(h.normal, ng) < 0 ? -h.normal : h.normal;

  // Secondary rays leave from where the pixel's footprint has grown to, and
  // clear the surface by its rounding error or by its box (point-boxes).
  double off = std::max(spawn_offset(ray.o, p), h.uncertainty);
  Footprint next{fp.width0 + fp.spread * h.t, fp.spread, 0, fp.tol_px};  // no clipping
  if (h.summary) {
    Material m;
    m.diffuse = h.albedo;
    Color c = direct(m, p, n, ng, view, h.surface, next, off);
    return c * h.coverage + scene_.background * (1 - h.coverage);
  }

  const Material& m = scene_.materials.at(h.material);
  Color c = direct(m, p, n, ng, view, h.surface, next, off);
  if (depth >= plan_.max_depth) return c;

  Color mirror{0, 0, 0};
  bool traced_mirror = false;
  auto mirror_ray = [&](RayType as) {
    if (!traced_mirror) {
      Ray rr{p + ng * off, normalize(reflect(ray.d, n))};
      mirror = trace(as, rr, next, depth + 1, h.surface);
      traced_mirror = true;
    }
    return mirror;
  };
  if (plan_.reflection && m.reflect > 0) c += mirror_ray(RayType::Reflection) * m.reflect;
  if (plan_.refraction && m.transmit > 0) {
    double eta = entering ? 1.0 / m.ior : m.ior;
    Vec3 t;
    if (refract(ray.d, n, eta, &t)) {
      Ray tr{p - ng * off, t};
      c += trace(RayType::Refraction, tr, next, depth + 1, h.surface) * m.transmit;
    } else {
      // Total internal reflection belongs to the refraction effect.
      c += mirror_ray(RayType::Refraction) * m.transmit;
    }
  }
  return c;
}

}  // namespace boxwood

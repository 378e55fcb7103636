// Helpers shared by the tests: scenes built in code, seeded random numbers,
// camera rays and relative comparisons.
#pragma once
#include <cmath>
#include <cstring>
#include <memory>
#include <numbers>
#include <random>
#include <vector>

#include "core/builder.h"
#include "core/camera.h"
#include "core/graph_stats.h"
#include "core/scene.h"

namespace boxwood::test {

// A scene built in code: a graph, its materials and a builder over both. The
// builder refers to the members, so a kit stays where it was made.
struct SceneKit {
  std::shared_ptr<MemoryGraph> graph = std::make_shared<MemoryGraph>();
  std::vector<Material> materials{Material{}};
  GraphBuilder builder{*graph, materials};

  SceneKit() = default;
  SceneKit(const SceneKit&) = delete;
  SceneKit& operator=(const SceneKit&) = delete;

  uint32_t add_material(Material m) {
    materials.push_back(m);
    return static_cast<uint32_t>(materials.size() - 1);
  }

  // The scene whose root is `root`, placed in the world by `place`.
  Scene scene(const Part& root, const Affine& place = Affine::identity()) const {
    Scene s;
    s.name = "test";
    s.nodes = graph;
    s.root = builder.root_edge(root, place);
    s.materials = materials;
    s.counts = count_nodes(*graph, root.node);
    return s;
  }
};

// Seeded, so every run of a test sees the same numbers.
class Rng {
 public:
  explicit Rng(uint64_t seed) : gen_(seed) {}
  double uniform(double lo, double hi) { return std::uniform_real_distribution<>(lo, hi)(gen_); }
  int integer(int lo, int hi) { return std::uniform_int_distribution<>(lo, hi)(gen_); }
  bool chance(double p) { return uniform(0, 1) < p; }
  Vec3 in_box(Vec3 lo, Vec3 hi) {
    return {uniform(lo.x, hi.x), uniform(lo.y, hi.y), uniform(lo.z, hi.z)};
  }
  Vec3 unit_vector() {
    double z = uniform(-1, 1), phi = uniform(0, 2 * std::numbers::pi);
    double r = std::sqrt(1 - z * z);
    return {r * std::cos(phi), r * std::sin(phi), z};
  }
  // A rotation about a random axis, a non-uniform scale in [smin, smax] and a
  // translation in [-reach, reach]³, applied in that order.
  Affine placement(double smin, double smax, double reach) {
    Affine s = Affine::scale({uniform(smin, smax), uniform(smin, smax), uniform(smin, smax)});
    Affine r = Affine::rotate(unit_vector(), uniform(-180, 180));
    Affine t = Affine::translate(in_box({-reach, -reach, -reach}, {reach, reach, reach}));
    return compose(t, compose(r, s));
  }

 private:
  std::mt19937_64 gen_;
};

// The same bits, not merely equal as numbers (-0 is not 0).
inline bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}
inline bool same_bits(Vec3 a, Vec3 b) {
  return same_bits(a.x, b.x) && same_bits(a.y, b.y) && same_bits(a.z, b.z);
}

inline bool close_rel(double a, double b, double rel) {
  return std::fabs(a - b) <= rel * std::max(std::fabs(a), std::fabs(b));
}

// The primary ray through the centre of pixel (i, j) of a w×h image of `v`.
inline Ray pixel_ray(const View& v, int w, int h, int i, int j) {
  return Camera::from_view(v, w, h).ray(i + 0.5, j + 0.5);
}

}  // namespace boxwood::test

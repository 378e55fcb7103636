// The brute-force reference the hierarchy search is checked against: every
// terminal instance of a scene, each tried in its own frame with the same
// intersect_terminal, with no bounding boxes and no pruning. It is meant to be
// obviously correct, not fast.
#pragma once
#include <array>
#include <cstddef>
#include <vector>

#include "core/trace.h"

namespace boxwood {

// One terminal instance: the node and the composed map from the world into its
// frame (the root edge's map first, then each edge's down the path).
struct TerminalInstance {
  NodePtr node;
  Affine world_to_local;
  uint64_t surface = 0;  // the path id the Tracer gives it (extend_path from kRootPath)
  int depth = 0;         // edges from the root node
};

// Every terminal instance below the scene's root, depth first in edge order.
// Throws std::length_error past `max_instances` (the unfolded tree can be huge)
// and std::runtime_error past kMaxDepth levels.
std::vector<TerminalInstance> terminal_instances(const Scene& scene,
                                                 size_t max_instances = size_t{1} << 22);

class ReferenceTracer {
 public:
  explicit ReferenceTracer(const Scene& scene);

  // The nearest hit in [tmin, tmax] over all instances but `exclude`; of
  // instances hit at the same t, the first in enumeration order.
  Hit nearest(const Ray& world, double tmin, double tmax, uint64_t exclude = 0) const;
  // Where the ray meets instance `surface` in [tmin, tmax]; kInfinity if it
  // misses it or there is no such instance.
  double hit_t(uint64_t surface, const Ray& world, double tmin, double tmax) const;
  // The product of k_t of every instance hit in [tmin, tmax] but `exclude`.
  double transmittance(const Ray& world, double tmin, double tmax, uint64_t exclude) const;

  const std::vector<TerminalInstance>& instances() const { return instances_; }

 private:
  const Scene& scene_;
  std::vector<TerminalInstance> instances_;
};

// An analytic reference for simple cases, computed in long double straight from
// world-space data, independent of the hierarchy's frames: the parallelepiped
// of points centre + Σ sᵢ·axis[i] with every |sᵢ| ≤ 1. One axis may be zero (a
// flat parallelogram).
struct WorldBox {
  Vec3 centre;
  std::array<Vec3, 3> axis;
};

// The world box of a box with half-extents `half` in a frame placed in the
// world by `local_to_world`.
WorldBox world_box(const Affine& local_to_world, Vec3 half);

// Where the ray meets the closed box, with intersect_terminal's rules: a solid
// box where the line enters it, a flat one where the ray crosses its plane
// inside it (an edge-on ray misses). kInfinity unless that t is in [tmin, tmax].
// `normal`, if given, gets the unit world normal of the face met, facing the
// ray's origin side.
double world_hit(const WorldBox& box, const Ray& r, double tmin, double tmax,
                 Vec3* normal = nullptr);

}  // namespace boxwood

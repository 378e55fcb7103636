// The Embree side of the race: a device whose allocations are counted, scenes
// from the race's triangles (one flat mesh, or prototypes and instances), and
// primary rays cast through the same camera as Boxwood's.
#pragma once
#include <atomic>
#include <memory>

#include "bench/race_meshes.h"
#include "core/camera.h"

namespace boxwood::race {

class EmbreeScene {
 public:
  // Builds (commits) the scene; `build_s` gets the commit time.
  static std::unique_ptr<EmbreeScene> flat(const Triangles& t);
  static std::unique_ptr<EmbreeScene> instanced(const Instanced& in);
  ~EmbreeScene();

  double build_s() const { return build_s_; }
  // Bytes Embree holds for the scene (geometry buffers and hierarchy).
  int64_t bytes() const;
  // The nearest hit distance of each pixel's centre ray (kInfinity: none),
  // rendered by 32×32 tiles on `threads` threads; returns seconds taken.
  double render(const Camera& cam, int w, int h, int threads, std::vector<float>* t) const;

 private:
  EmbreeScene();
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double build_s_ = 0;
};

}  // namespace boxwood::race

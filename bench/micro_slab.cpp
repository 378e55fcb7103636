// Micro-benchmarks of the two inner loops: the slab test, and the nearest-hit
// search of primary rays through the built-in city (one thread).
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "core/box.h"
#include "core/camera.h"
#include "core/trace.h"
#include "scenes/builtin.h"

namespace boxwood {
namespace {

// Rays from a shell around a unit box towards random points near it: about
// a quarter of them pierce it, hits and misses mixed as in a search.
std::vector<Ray> rays_at_box(size_t n) {
  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Ray> rays(n);
  for (Ray& r : rays) {
    Vec3 o{u(gen), u(gen), u(gen)};
    o = normalize(o) * 4.0;
    Vec3 target{1.5 * u(gen), 1.5 * u(gen), 1.5 * u(gen)};
    r = {o, target - o};
  }
  return rays;
}

void BM_SlabTest(benchmark::State& state) {
  std::vector<Ray> rays = rays_at_box(4096);
  Vec3 half{1, 0.5, 0.25};
  size_t i = 0, hits = 0;
  for (auto _ : state) {
    Interval iv;
    hits += slab_test(half, rays[i], 0, kInfinity, &iv);
    benchmark::DoNotOptimize(iv);
    i = (i + 1) % rays.size();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
  state.counters["hit_fraction"] =
      static_cast<double>(hits) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_SlabTest);

// Primary rays of the city's default view on a W×H grid, traced one at a time.
void BM_NearestCity(benchmark::State& state) {
  Scene scene = load_builtin("city");
  const View& view = scene.views.front();
  int w = static_cast<int>(state.range(0)), h = w * 3 / 4;
  Camera cam = Camera::from_view(view, w, h);
  std::vector<Ray> rays;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) rays.push_back(cam.ray(x + 0.5, y + 0.5));
  TraceCounters counters;
  Tracer tracer(scene, counters);
  Footprint fp;
  fp.spread = cam.pixel_spread();
  size_t i = 0, hits = 0;
  for (auto _ : state) {
    Hit hit = tracer.nearest(RayType::Primary, rays[i], 0, kInfinity, fp);
    hits += hit.found();
    benchmark::DoNotOptimize(hit);
    i = (i + 1) % rays.size();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
  double n = static_cast<double>(state.iterations());
  state.counters["hit_fraction"] = static_cast<double>(hits) / n;
  state.counters["box_tests_per_ray"] = static_cast<double>(counters.total_box_tests()) / n;
}
BENCHMARK(BM_NearestCity)->Arg(256);

}  // namespace
}  // namespace boxwood

BENCHMARK_MAIN();

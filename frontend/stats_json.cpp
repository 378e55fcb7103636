#include "frontend/stats_json.h"

#include "store/counts_json.h"

namespace boxwood {

using nlohmann::json;

json cache_json(const CacheCounters& c) {
  return {{"hits", c.hits},
          {"misses", c.misses},
          {"evictions", c.evictions},
          {"store_reads", c.store_reads},
          {"store_bytes", c.store_bytes},
          {"expansions", c.expansions},
          {"expand_s", static_cast<double>(c.expand_ns) * 1e-9},
          {"resident_bytes", c.resident_bytes},
          {"peak_bytes", c.peak_bytes},
          {"budget_bytes", c.budget_bytes}};
}

json stats_json(const Scene& scene, const RenderResult& r, const RenderSettings& s) {
  json rays = json::object(), tests = json::object(), visits = json::object();
  for (int t = 0; t < kRayTypes; ++t) {
    const char* name = ray_type_name(static_cast<RayType>(t));
    rays[name] = r.counters.rays[t];
    tests[name] = r.counters.box_tests[t];
    visits[name] = r.counters.nodes_visited[t];
  }
  uint64_t pixels = static_cast<uint64_t>(s.width) * static_cast<uint64_t>(s.height);
  return {
      {"scene", scene.name},
      {"time_s", r.time_s},
      {"image", {{"width", s.width}, {"height", s.height}, {"spp", s.spp}, {"lod_px", s.lod_px}}},
      {"rays", rays},
      {"box_tests", r.counters.total_box_tests()},
      {"nodes_visited", r.counters.total_nodes_visited()},
      {"box_tests_by_type", tests},
      {"nodes_visited_by_type", visits},
      {"clipped", r.counters.clipped},
      {"max_depth", r.counters.max_depth},
      {"mrays_per_s", r.time_s > 0 ? static_cast<double>(r.counters.rays[0]) / r.time_s / 1e6 : 0},
      {"pixels", pixels},
      {"cache", cache_json(scene.nodes->cache_counters())},
      {"nodes", counts_to_json(scene.counts)}};
}

}  // namespace boxwood

#include <cstdio>
#include <memory>

#include "cmd/commands.h"
#include "core/graph_stats.h"
#include "frontend/source.h"
#include "frontend/stats_json.h"
#include "store/counts_json.h"

namespace boxwood {

namespace {

struct InfoArgs {
  std::string source;
  bool json = false;
};

int run_info(const InfoArgs& a) {
  Scene s = open_source(a.source, {});
  Vec3 lo, hi;
  scene_bounds(s, &lo, &hi);
  nlohmann::json views = nlohmann::json::array();
  for (const View& v : s.views) views.push_back(v.name);
  nlohmann::json effects = nlohmann::json::array();
  if (s.effects.shadows) effects.push_back("shadows");
  if (s.effects.reflection) effects.push_back("reflection");
  if (s.effects.refraction) effects.push_back("refraction");
  if (a.json) {
    nlohmann::json j = {{"scene", s.name},
                        {"nodes", counts_to_json(s.counts)},
                        {"bounds", {{lo.x, lo.y, lo.z}, {hi.x, hi.y, hi.z}}},
                        {"materials", s.materials.size()},
                        {"lights", s.lights.size()},
                        {"views", views},
                        {"effects", effects},
                        {"generation", s.generation}};
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  const NodeCounts& c = s.counts;
  std::printf("scene               %s\n", s.name.c_str());
  std::printf("nodes stored        %llu (%llu terminal)\n", (unsigned long long)c.stored,
              (unsigned long long)c.terminal_stored);
  std::printf("terminals instanced %llu%s\n", (unsigned long long)c.terminal_instanced,
              c.terminal_instanced == ~0ull ? " (saturated)" : "");
  std::printf("edges               %llu\n", (unsigned long long)c.edges);
  std::printf("nodes merged        %llu\n", (unsigned long long)c.merged);
  std::printf("depth               %d\n", c.depth);
  std::printf("bytes               %llu\n", (unsigned long long)c.bytes);
  std::printf("bounds              (%g, %g, %g) .. (%g, %g, %g)\n", lo.x, lo.y, lo.z, hi.x, hi.y,
              hi.z);
  std::printf("views               %s\n", views.dump().c_str());
  std::printf("effects             %s\n", effects.dump().c_str());
  return 0;
}

}  // namespace

Command add_info_command(CLI::App& app) {
  auto a = std::make_shared<InfoArgs>();
  CLI::App* c = app.add_subcommand("info", "Stored and instanced node counts, bounds, views");
  c->add_option("source", a->source, "Scene file, store, or builtin:NAME")->required();
  c->add_flag("--json", a->json, "Print JSON");
  return [a] { return run_info(*a); };
}

}  // namespace boxwood

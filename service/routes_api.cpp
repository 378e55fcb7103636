#include "service/routes_api.h"

#include "core/graph_stats.h"
#include "frontend/stats_json.h"
#include "service/http_util.h"
#include "store/counts_json.h"

namespace boxwood {

using nlohmann::json;

namespace {

json vec_json(Vec3 v) {
  return json::array({v.x, v.y, v.z});
}

void add(CacheCounters& a, const CacheCounters& b) {
  a.hits += b.hits;
  a.misses += b.misses;
  a.evictions += b.evictions;
  a.store_reads += b.store_reads;
  a.store_bytes += b.store_bytes;
  a.expansions += b.expansions;
  a.expand_ns += b.expand_ns;
  a.resident_bytes += b.resident_bytes;
  a.peak_bytes += b.peak_bytes;
  a.budget_bytes += b.budget_bytes;
}

// The render work of /api/stats: the keys of `render --stats`.
json work_json(const RenderTotals& t) {
  json rays = json::object();
  for (int k = 0; k < kRayTypes; ++k)
    rays[ray_type_name(static_cast<RayType>(k))] = t.counters.rays[k];
  return {{"renders", t.renders},
          {"time_s", t.time_s},
          {"rays", rays},
          {"box_tests", t.counters.total_box_tests()},
          {"nodes_visited", t.counters.total_nodes_visited()}};
}

json scene_json(const ServiceState& st, const ServedScene& s) {
  const Scene& sc = *s.scene;
  json views = json::array();
  for (const View& v : sc.views)
    views.push_back({{"name", v.name},
                     {"eye", vec_json(v.eye)},
                     {"look", vec_json(v.look)},
                     {"up", vec_json(v.up)},
                     {"fov", v.fov}});
  Vec3 lo, hi;
  scene_bounds(sc, &lo, &hi);
  return {{"name", s.name},
          {"generation", sc.generation},
          {"views", views},
          {"nodes", counts_to_json(sc.counts)},
          {"bounds", {{"lo", vec_json(lo)}, {"hi", vec_json(hi)}}},
          {"background", vec_json(sc.background)},
          {"effects",
           {{"shadows", sc.effects.shadows},
            {"reflection", sc.effects.reflection},
            {"refraction", sc.effects.refraction},
            {"max_depth", sc.effects.max_depth}}},
          {"root", sc.root.child},
          {"tile_size", 256},
          {"max_zoom", st.options.limits.max_zoom},
          {"tile_spp", st.options.tile_spp},
          {"editable", st.editable(s)}};
}

json stats(const ServiceState& st) {
  json scenes = json::object();
  RenderTotals all;
  CacheCounters cache;
  NodeCounts nodes;
  for (const auto& s : st.scenes.all()) {
    RenderTotals t = st.scenes.totals(s->name);
    CacheCounters c = s->scene->nodes->cache_counters();
    json j = work_json(t);
    j["cache"] = cache_json(c);
    j["nodes"] = counts_to_json(s->scene->counts);
    j["generation"] = s->scene->generation;
    scenes[s->name] = j;
    all.renders += t.renders;
    all.time_s += t.time_s;
    all.counters.add(t.counters);
    add(cache, c);
    nodes.stored += s->scene->counts.stored;
    nodes.terminal_stored += s->scene->counts.terminal_stored;
    nodes.terminal_instanced += s->scene->counts.terminal_instanced;
    nodes.edges += s->scene->counts.edges;
    nodes.bytes += s->scene->counts.bytes;
    nodes.depth = std::max(nodes.depth, s->scene->counts.depth);
  }
  TileCacheCounters tc = st.tiles.counters();
  RenderGate::Counters g = st.gate.counters();
  json out = work_json(all);
  out["uptime_s"] = std::chrono::duration<double>(Clock::now() - st.started).count();
  out["cache"] = cache_json(cache);
  out["nodes"] = counts_to_json(nodes);
  out["tile_cache"] = {{"hits", tc.hits},
                       {"misses", tc.misses},
                       {"coalesced", tc.coalesced},
                       {"evictions", tc.evictions},
                       {"entries", tc.entries},
                       {"bytes", tc.bytes},
                       {"budget_bytes", tc.budget_bytes}};
  out["renders_in_flight"] = g.active;
  out["renders_queued"] = g.queued;
  out["renders_refused"] = g.refused_full + g.timed_out;
  out["scenes"] = scenes;
  return out;
}

void write_gauges(const ServiceState& st, PromWriter& w) {
  RenderGate::Counters g = st.gate.counters();
  w.family("boxwood_renders_in_flight", "gauge", "Renders running now");
  w.sample("boxwood_renders_in_flight", g.active);
  w.family("boxwood_renders_queued", "gauge", "Renders waiting for a slot");
  w.sample("boxwood_renders_queued", g.queued);
  w.family("boxwood_renders_refused_total", "counter", "Renders answered 503, by reason");
  w.sample("boxwood_renders_refused_total", static_cast<double>(g.refused_full),
           prom_label("reason", "queue_full"));
  w.sample("boxwood_renders_refused_total", static_cast<double>(g.timed_out),
           prom_label("reason", "queue_deadline"));
  w.family("boxwood_connections_refused_total", "counter",
           "Connections closed by the slow-client guard, by reason");
  w.sample("boxwood_connections_refused_total", static_cast<double>(st.guard.refused()),
           prom_label("reason", "per_client"));
  w.sample("boxwood_connections_refused_total", static_cast<double>(st.guard.cut()),
           prom_label("reason", "head_deadline"));
  w.sample("boxwood_connections_refused_total", static_cast<double>(st.guard.oversized()),
           prom_label("reason", "head_size"));

  TileCacheCounters tc = st.tiles.counters();
  auto counter = [&](const char* name, const char* help, uint64_t v) {
    w.family(name, "counter", help);
    w.sample(name, static_cast<double>(v));
  };
  auto gauge = [&](const char* name, const char* help, double v) {
    w.family(name, "gauge", help);
    w.sample(name, v);
  };
  counter("boxwood_tile_cache_hits_total", "Encoded images served from the cache", tc.hits);
  counter("boxwood_tile_cache_misses_total", "Encoded images rendered for the cache", tc.misses);
  counter("boxwood_tile_cache_coalesced_total", "Requests that waited for the same image's render",
          tc.coalesced);
  counter("boxwood_tile_cache_evictions_total", "Images dropped to stay in budget", tc.evictions);
  gauge("boxwood_tile_cache_bytes", "Bytes held by the image cache", static_cast<double>(tc.bytes));
  gauge("boxwood_tile_cache_entries", "Images held by the image cache",
        static_cast<double>(tc.entries));
  gauge("boxwood_tile_cache_budget_bytes", "Byte budget of the image cache",
        static_cast<double>(tc.budget_bytes));
  if (BoundedTaskQueue* q = st.connections.load()) {
    gauge("boxwood_http_connections_busy", "Connections being served", q->busy());
    gauge("boxwood_http_connections_pending", "Accepted connections waiting for a worker",
          q->pending());
  }
  gauge("boxwood_uptime_seconds", "Seconds since start",
        std::chrono::duration<double>(Clock::now() - st.started).count());

  // The working set of each scene (all zero for scenes held wholly in memory).
  struct Field {
    const char* name;
    const char* type;
    const char* help;
    uint64_t CacheCounters::*member;
  };
  const Field fields[] = {
      {"boxwood_working_set_hits_total", "counter", "Working-set hits", &CacheCounters::hits},
      {"boxwood_working_set_misses_total", "counter", "Working-set misses", &CacheCounters::misses},
      {"boxwood_working_set_evictions_total", "counter", "Working-set evictions",
       &CacheCounters::evictions},
      {"boxwood_working_set_store_reads_total", "counter", "Store reads",
       &CacheCounters::store_reads},
      {"boxwood_working_set_store_bytes_total", "counter", "Bytes read from the store",
       &CacheCounters::store_bytes},
      {"boxwood_working_set_expansions_total", "counter", "Deferred nodes expanded",
       &CacheCounters::expansions},
      {"boxwood_working_set_resident_bytes", "gauge", "Bytes resident",
       &CacheCounters::resident_bytes},
      {"boxwood_working_set_peak_bytes", "gauge", "Peak bytes resident",
       &CacheCounters::peak_bytes},
      {"boxwood_working_set_budget_bytes", "gauge", "Byte budget", &CacheCounters::budget_bytes},
  };
  auto scenes = st.scenes.all();
  for (const Field& f : fields) {
    w.family(f.name, f.type, f.help);
    for (const auto& s : scenes)
      w.sample(f.name, static_cast<double>(s->scene->nodes->cache_counters().*f.member),
               prom_label("scene", s->name));
  }
  w.family("boxwood_scene_generation", "gauge", "Generation of each scene (bumped by edits)");
  for (const auto& s : scenes)
    w.sample("boxwood_scene_generation", static_cast<double>(s->scene->generation),
             prom_label("scene", s->name));
}

}  // namespace

void install_api_routes(httplib::Server& server, ServiceState& st) {
  server.Get("/healthz", route("healthz", [&st](const auto&, auto& res) {
               send_json(res, 200, {{"status", "ok"}, {"scenes", st.scenes.all().size()}});
             }));
  server.Get("/metrics", route("metrics", [&st](const auto&, auto& res) {
               PromWriter w;
               st.metrics.write(w);
               write_gauges(st, w);
               res.set_content(w.text(), "text/plain; version=0.0.4; charset=utf-8");
             }));
  server.Get("/api/stats",
             route("stats", [&st](const auto&, auto& res) { send_json(res, 200, stats(st)); }));
  server.Get("/api/scenes", route("scenes", [&st](const auto&, auto& res) {
               json list = json::array();
               for (const auto& s : st.scenes.all()) {
                 json views = json::array();
                 for (const View& v : s->scene->views) views.push_back(v.name);
                 list.push_back({{"name", s->name},
                                 {"generation", s->scene->generation},
                                 {"views", views},
                                 {"editable", st.editable(*s)}});
               }
               send_json(res, 200, {{"scenes", list}});
             }));
  server.Get(R"(/api/scenes/([^/]+))", route("scene", [&st](const auto& req, auto& res) {
               auto s = st.scenes.find(req.matches[1]);
               if (!s) throw HttpError(404, "no scene '" + std::string(req.matches[1]) + "'");
               send_json(res, 200, scene_json(st, *s));
             }));
}

}  // namespace boxwood

// Everything the routes of one `boxwood serve` share.
#pragma once
#include <atomic>
#include <mutex>
#include <string>

#include "service/connection_guard.h"
#include "service/metrics.h"
#include "service/render_gate.h"
#include "service/scene_registry.h"
#include "service/serve_limits.h"
#include "service/task_queue.h"
#include "service/tile_cache.h"

namespace boxwood {

struct ServeOptions {
  ServeLimits limits;
  WorkingSetOptions cache;  // every scene's working set
  int tile_spp = 1;         // samples per pixel of tiles
  double tile_lod_px = 0;   // resolution clipping of tiles (0: exact)
  std::string leaflet_dir = "/usr/share/javascript/leaflet";
  std::string chartjs_dir = "/usr/share/javascript/chart.js";
  std::string token;  // the editor's bearer token; empty: the editor is off
};

struct ServiceState {
  ServiceState(SceneRegistry& registry, ServeOptions opts)
      : options(std::move(opts)),
        scenes(registry),
        tiles(static_cast<size_t>(options.limits.tile_cache_bytes)),
        gate(options.limits.max_renders, options.limits.max_queued),
        guard(options.limits.head_deadline_s, options.limits.max_client_connections,
              options.limits.max_head_bytes) {}

  const ServeOptions options;
  SceneRegistry& scenes;
  Metrics metrics;
  TileCache tiles;
  TileCache empty_tiles{1 << 20};  // the few distinct background tiles, encoded once
  RenderGate gate;
  // The connection queue while the server listens (cpp-httplib owns it).
  std::atomic<BoundedTaskQueue*> connections{nullptr};
  // Slow clients' bounds; acts once installed (`boxwood serve` does).
  ConnectionGuard guard;
  const Clock::time_point started = Clock::now();
  // One edit at a time (each copies its store: service/store_copy_edit.h).
  std::mutex edit_mutex;
  bool editable(const ServedScene& s) const { return s.is_store && !options.token.empty(); }
};

}  // namespace boxwood

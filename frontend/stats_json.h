// The stats JSON of `render --stats` and /api/stats (docs/CLI.md).
#pragma once
#include <nlohmann/json.hpp>

#include "core/render.h"

namespace boxwood {

nlohmann::json stats_json(const Scene& scene, const RenderResult& r, const RenderSettings& s);
nlohmann::json cache_json(const CacheCounters& c);

}  // namespace boxwood

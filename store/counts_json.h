// NodeCounts as JSON, one codec for the store's meta table, `info --json`, the
// stats JSON and the service's API (docs/STORE.md, "counts").
#pragma once
#include <nlohmann/json.hpp>

#include "core/graph_stats.h"

namespace boxwood {

nlohmann::json counts_to_json(const NodeCounts& c);
// Throws nlohmann::json::exception for a missing or mistyped key.
NodeCounts counts_from_json(const nlohmann::json& j);

}  // namespace boxwood

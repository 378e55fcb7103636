// GET /healthz, /metrics (Prometheus text), /api/stats, /api/scenes and
// /api/scenes/{scene}.
#pragma once
#include <httplib.h>

#include "service/service_state.h"

namespace boxwood {

void install_api_routes(httplib::Server& server, ServiceState& state);

}  // namespace boxwood

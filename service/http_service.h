// One `boxwood serve`: the cpp-httplib server with every limit of
// ServeLimits, the defences its version (0.11.4) needs, and all routes.
#pragma once
#include <httplib.h>

#include "service/service_state.h"

namespace boxwood {

// Configures `server` (limits, connection queue, request checks, JSON errors,
// metrics) and installs every route. `state` must outlive the server.
void configure_server(httplib::Server& server, ServiceState& state);

}  // namespace boxwood

// One `boxwood serve`: the cpp-httplib server with every limit of
// ServeLimits, the defences its version (0.11.4) needs, and all routes.
#pragma once
#include <httplib.h>

#include "service/service_state.h"

namespace boxwood {

// Configures `server` (limits, connection queue, request checks, JSON errors,
// metrics) and installs every route. `state` must outlive the server.
// Before the server binds: socket options apply to the listening socket.
void configure_server(httplib::Server& server, ServiceState& state);

// Every answer names this server in X-Boxwood-Replica: behind a load
// balancer, which replica made it. Only [A-Za-z0-9._:-] (checked by the caller).
void name_replica(httplib::Server& server, const std::string& name);

}  // namespace boxwood

// GET / (the viewer), /viewer/{file} (its script and style, compiled in) and
// /leaflet/{file} (Debian's libjs-leaflet, read once at start from a fixed list
// of names: nothing from the request ever reaches the file system).
#pragma once
#include <httplib.h>

#include "service/service_state.h"

namespace boxwood {

void install_static_routes(httplib::Server& server, ServiceState& state);

}  // namespace boxwood

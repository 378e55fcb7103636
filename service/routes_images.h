// GET /api/scenes/{scene}/views/{view}/tiles/{z}/{x}/{y}.{png|jpg|exr} and
// GET /api/scenes/{scene}/render.{png|jpg|exr}?view=&eye=&look=&up=&fov=&w=&h=&spp=&lod=
#pragma once
#include <httplib.h>

#include "service/service_state.h"

namespace boxwood {

void install_image_routes(httplib::Server& server, ServiceState& state);

}  // namespace boxwood

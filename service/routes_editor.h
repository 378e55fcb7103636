// The structure editor, the paper's: walk the hierarchy and change it.
//   GET    /api/scenes/{scene}/nodes                 the root edge
//   GET    /api/scenes/{scene}/nodes/{id|root}       a node: its box, edges, summary
//   POST   /api/scenes/{scene}/nodes                 create a node (201)
//   PATCH  /api/scenes/{scene}/nodes/{id}            move it under all parents, or set a material
//   DELETE /api/scenes/{scene}/nodes/{id}            delete an unreferenced node
//   POST   /api/scenes/{scene}/nodes/{id}/edges      add an edge (201)
//   PATCH  /api/scenes/{scene}/nodes/{id}/edges/{i}  change an edge's map
//   DELETE /api/scenes/{scene}/nodes/{id}/edges/{i}  remove an edge
// Reading works for every scene; changes need a store (a .db), the server's
// token (Authorization: Bearer), and are one transaction each that bumps the
// scene's generation (so every ETag of it changes).
#pragma once
#include <httplib.h>

#include "service/service_state.h"

namespace boxwood {

void install_editor_routes(httplib::Server& server, ServiceState& state);

}  // namespace boxwood

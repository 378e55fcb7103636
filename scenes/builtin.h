// Scenes that need no files: builtin:NAME[?key=value&...].
#pragma once
#include <string>
#include <vector>

#include "core/builder.h"
#include "core/scene.h"

namespace boxwood {

// Names of the built-in scenes.
std::vector<std::string> builtin_names();

// `spec` is what follows "builtin:", e.g. "city" or "city?size=8&unique=1".
// Throws SceneError for an unknown name or option. With a `sink`, the nodes
// stream to it as they are built (see load_scene_text).
Scene load_builtin(const std::string& spec, GraphSink* sink = nullptr);

}  // namespace boxwood

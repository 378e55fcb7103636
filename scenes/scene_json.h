// The JSON scene format (scenes/README.md) → a Scene held in memory.
#pragma once
#include <functional>
#include <stdexcept>
#include <string>

#include "core/builder.h"
#include "core/scene.h"

namespace boxwood {

// Every problem with a scene's text: the message names the place
// ("file:line:column" for syntax, "file: definitions.x.size" for content).
struct SceneError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Parses and builds a scene. `origin` names it in messages; relative file
// references resolve against `base_dir`. With a `sink` (a store being built)
// the nodes stream to it as they are built, and the scene's graph is empty.
Scene load_scene_text(const std::string& text, const std::string& origin,
                      const std::string& base_dir, GraphSink* sink = nullptr);
Scene load_scene_file(const std::string& path, GraphSink* sink = nullptr);

// What a generator definition (city, tree, ...) sees of the scene being built.
struct GeneratorContext {
  GraphBuilder& builder;
  // The index of the scene's material `name`, adding `fallback` under that name
  // when the scene does not define it.
  std::function<uint32_t(const std::string& name, const Material& fallback)> material;
};

}  // namespace boxwood

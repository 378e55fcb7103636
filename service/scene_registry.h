// The scenes one `boxwood serve` serves, by URL name. Each is a snapshot that
// an edit replaces whole: a request takes the snapshot once and renders from
// it, so it never sees half an edit.
#pragma once
#include <map>
#include <memory>
#include <mutex>
#include <shared_mutex>
#include <string>
#include <vector>

#include "core/render.h"
#include "frontend/source.h"
#include "service/scene_guard.h"

namespace boxwood {

struct ServedScene {
  std::string name;    // [A-Za-z0-9_-]+, unique
  std::string source;  // as given
  // The identity of what is rendered apart from the generation: the source,
  // its file's size and modification time, and the binary's; part of every
  // ETag, so a changed file or a rebuilt renderer never matches an old tag.
  uint64_t fingerprint = 0;
  std::shared_ptr<const Scene> scene;
  WorkingSetOptions cache;  // how it was opened, to open it again after an edit
  bool is_store = false;    // a node store: the only kind the editor can change
  // Shared by every snapshot of the scene (service/scene_guard.h).
  std::shared_ptr<SceneGuard> guard;
};

// A scene held for reading: its guard held shared, then the snapshot taken,
// so no edit can replace or rewrite it while this lives.
struct ReadLockedScene {
  std::shared_ptr<SceneGuard> guard;
  std::shared_lock<SceneGuard> lock;
  std::shared_ptr<const ServedScene> served;
};

// What the renders of one scene have cost, for /api/stats.
struct RenderTotals {
  uint64_t renders = 0;
  double time_s = 0;
  TraceCounters counters;
};

class SceneRegistry {
 public:
  // `arg` is SOURCE or NAME=SOURCE. Without a name, a builtin is named after
  // itself and a file after its stem; clashes get -2, -3, ... Throws what
  // open_source throws, or std::invalid_argument for a bad NAME.
  void add(const std::string& arg, const WorkingSetOptions& cache);

  std::shared_ptr<const ServedScene> find(const std::string& name) const;
  // Null when there is no such scene. Blocks while the scene is being edited.
  std::unique_ptr<ReadLockedScene> read(const std::string& name) const;
  std::vector<std::shared_ptr<const ServedScene>> all() const;

  // Replaces the snapshot of scene `name` (after an edit).
  void publish(const std::string& name, std::shared_ptr<const Scene> scene);

  void add_render(const std::string& name, const RenderResult& r);
  RenderTotals totals(const std::string& name) const;

 private:
  mutable std::mutex mutex_;
  std::map<std::string, std::shared_ptr<const ServedScene>> scenes_;
  std::map<std::string, RenderTotals> totals_;
};

// True for names of the form [A-Za-z0-9_-]{1,64}.
bool valid_scene_name(const std::string& name);

}  // namespace boxwood

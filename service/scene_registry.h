// The scenes one `boxwood serve` serves, by URL name. Each is a snapshot that
// is replaced whole: a request takes the snapshot once and renders from it,
// so it never sees half an edit.
//
// A store may be changed by another process — the primary of a group of
// replicas publishes each edit by renaming an edited copy over the store
// (service/store_copy_edit.h). Every lookup compares the file the path names
// now with the one the snapshot was opened from (device, inode, size, time);
// when they differ the store is opened again and the new snapshot published.
// A request arriving after the rename therefore sees the new generation (on
// a local file system at once; over NFS within its attribute cache time,
// `actimeo`), while renders under way finish on the old file, which stays
// readable (store/node_store.h): no image mixes two generations.
#pragma once
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "core/render.h"
#include "frontend/source.h"

namespace boxwood {

// Which file a path named, as far as a reader can tell.
struct FileStamp {
  uint64_t device = 0, inode = 0, size = 0;
  int64_t mtime_ns = 0;
  bool operator==(const FileStamp&) const = default;
};
FileStamp stamp_of(const std::string& path);  // all zeros when there is no file

struct ServedScene {
  std::string name;    // [A-Za-z0-9_-]+, unique
  std::string source;  // as given
  // The identity of what is rendered apart from the generation: the source,
  // its file's size and modification time, and the binary's; part of every
  // ETag, so a changed file or a rebuilt renderer never matches an old tag.
  // Replicas opening the same file with the same binary agree on it.
  uint64_t fingerprint = 0;
  std::shared_ptr<const Scene> scene;
  WorkingSetOptions cache;  // how it was opened, to open it again
  bool is_store = false;    // a node store: the only kind the editor can change
  FileStamp file;           // a store's file when it was opened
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

  // The current snapshot (a store's opened again first if its file was
  // replaced), or null when there is no such scene.
  std::shared_ptr<const ServedScene> find(const std::string& name);
  std::vector<std::shared_ptr<const ServedScene>> all();

  // Opens scene `name`'s store again and publishes it (after an edit).
  // Throws what open_source throws.
  std::shared_ptr<const ServedScene> reopen(const std::string& name);

  void add_render(const std::string& name, const RenderResult& r);
  RenderTotals totals(const std::string& name) const;

 private:
  std::shared_ptr<const ServedScene> current(const std::string& name) const;
  std::shared_ptr<const ServedScene> fresh(std::shared_ptr<const ServedScene> s);
  std::shared_ptr<const ServedScene> open_again(const ServedScene& s);

  mutable std::mutex mutex_;
  std::map<std::string, std::shared_ptr<const ServedScene>> scenes_;
  std::map<std::string, RenderTotals> totals_;
  // One opening at a time; a file that failed to open is not tried again
  // until it changes.
  std::mutex reopen_mutex_;
  std::map<std::string, FileStamp> failed_;
};

// True for names of the form [A-Za-z0-9_-]{1,64}.
bool valid_scene_name(const std::string& name);

}  // namespace boxwood

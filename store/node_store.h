// A store opened for rendering: read-only and immutable, its clusters read by
// a small pool of SQLite connections that render threads borrow one at a time.
// It is the working set's loader: a block is a cluster.
//
// It reads one file for its whole life: the one its path named when it was
// opened. A store replaced by a rename (an edit published by a server, a new
// `boxwood build`) is not read by an open NodeStore — a connection opened
// later is checked to be on the same file, and refused if not — so a render
// never mixes two versions; the new file is seen by opening the store again.
#pragma once
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "core/scene.h"
#include "store/meta.h"
#include "store/working_set.h"

namespace boxwood {

struct NodeStoreOptions {
  // Let SQLite map the file into memory: worth it when the whole store may be
  // resident anyway (an unlimited budget); under a budget the mapped pages
  // would count in resident memory beyond it.
  bool mmap = false;
  int page_cache_kib = 512;  // SQLite's own cache, per connection
};

class NodeStore final : public BlockLoader {
 public:
  // Opens and checks `path` (docs/STORE.md, "Reading"); throws StoreError with
  // the reason: not there, not SQLite, truncated, not a store, another format
  // version, damaged meta.
  NodeStore(std::string path, NodeStoreOptions options);
  ~NodeStore() override;

  BlockRef locate(NodeId id) const override;
  // Throws StoreError for a missing or damaged cluster.
  Block load(uint64_t cluster) override;
  std::string name() const override { return path_; }

  // The scene it holds, without nodes (Scene::nodes is empty).
  const Scene& scene() const { return scene_; }
  const StoreLayout& layout() const { return layout_; }

 private:
  class Connection;
  std::unique_ptr<Connection> borrow();
  void give_back(std::unique_ptr<Connection> c);
  bool still_the_file() const;

  std::string path_;
  NodeStoreOptions options_;
  std::mutex pool_mutex_;
  std::condition_variable returned_;
  std::vector<std::unique_ptr<Connection>> pool_;
  uint64_t device_ = 0, inode_ = 0;  // the file read
  bool replaced_ = false;            // the path names another file now
  Scene scene_;
  StoreLayout layout_;
  uint64_t file_bytes_ = 0;
};

// The scene in the store at `path`, its nodes behind a working set with these
// options. Throws StoreError.
Scene open_store(const std::string& path, const WorkingSetOptions& cache);

}  // namespace boxwood

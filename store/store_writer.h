// Writes a store (docs/STORE.md) as the scene is built: a GraphSink that, at
// each checkpoint, lays the nodes held out in clusters, writes them in one
// transaction and releases them, keeping only each node's new id and counts.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "core/builder.h"
#include "store/meta.h"

namespace boxwood {

class Database;
class Statement;

struct StoreWriteOptions {
  uint64_t cluster_target_bytes = 32 << 10;
};

class StoreWriter final : public GraphSink {
 public:
  // Creates the tables in `path`, a new or empty file.
  explicit StoreWriter(const std::string& path, StoreWriteOptions o = {});
  ~StoreWriter() override;

  // Throws StoreError for an edge to a node not built before its parent (so a
  // store is acyclic by construction) and for write failures.
  void flush(MemoryGraph& graph, NodeId finished) override;
  NodeCounts counts(NodeId root) const override;

  // Writes the meta table for `scene`, whose root edge's child is a graph id
  // written by an earlier flush, and closes the file.
  void finish(const Scene& scene);
  const StoreLayout& layout() const { return layout_; }

 private:
  struct Tally {
    uint64_t terminals = 0;  // terminal leaves of the unfolded tree below, saturating
    int depth = 0;
  };
  void tally(const Node& n, NodeId id);
  NodeId written(NodeId graph_id) const;

  std::string path_;
  StoreWriteOptions options_;
  std::unique_ptr<Database> db_;
  std::unique_ptr<Statement> insert_;
  std::vector<NodeId> stored_;  // graph id → stored id
  std::vector<Tally> tallies_;  // graph id → counts below
  NodeCounts totals_;
  StoreLayout layout_;
};

}  // namespace boxwood

#include "store/store_writer.h"

#include "core/terminal.h"
#include "store/cluster_plan.h"
#include "store/format.h"
#include "store/record.h"
#include "store/sqlite_db.h"
#include "store/store_error.h"

namespace boxwood {

StoreWriter::StoreWriter(const std::string& path, StoreWriteOptions o) : path_(path), options_(o) {
  if (options_.cluster_target_bytes == 0)
    throw StoreError(path + ": the cluster target must be > 0");
  db_ = std::make_unique<Database>(path, OpenMode::Create);
  // The file is a temporary one, renamed into place only when complete, so
  // neither a journal nor syncs on the way would protect anything.
  db_->exec("PRAGMA page_size=" + std::to_string(kStorePageSize));
  db_->exec("PRAGMA journal_mode=OFF");
  db_->exec("PRAGMA synchronous=OFF");
  db_->exec("PRAGMA application_id=" + std::to_string(kStoreApplicationId));
  db_->exec(
      "CREATE TABLE meta(key TEXT PRIMARY KEY, value BLOB NOT NULL) WITHOUT ROWID;"
      "CREATE TABLE clusters(id INTEGER PRIMARY KEY, nodes INTEGER NOT NULL, data BLOB NOT NULL);");
  insert_ =
      std::make_unique<Statement>(*db_, "INSERT INTO clusters(id, nodes, data) VALUES(?, ?, ?)");
  layout_.cluster_target_bytes = options_.cluster_target_bytes;
}

StoreWriter::~StoreWriter() = default;

void StoreWriter::tally(const Node& n, NodeId id) {
  Tally t;
  if (n.kind == NodeKind::Terminal) {
    t.terminals = terminal_surface_count(n);
    totals_.terminal_stored += t.terminals;
  }
  for (size_t i = 0; i < n.children.size(); ++i) {
    NodeId child = n.children.id(i);
    if (child >= id)
      throw StoreError(path_ + ": node " + std::to_string(id) + " refers to node " +
                       std::to_string(child) + ", which was not built before it");
    const Tally& c = tallies_[child];
    t.terminals =
        t.terminals + c.terminals < t.terminals ? ~uint64_t{0} : t.terminals + c.terminals;
    t.depth = std::max(t.depth, c.depth + 1);
  }
  tallies_[id] = t;
  totals_.stored++;
  totals_.edges += n.children.size();
  totals_.bytes += node_bytes(n);
}

void StoreWriter::flush(MemoryGraph& graph, NodeId finished) {
  if (graph.size() == 0) return;
  if (graph.first_id() != stored_.size())
    throw StoreError(path_ + ": nodes were released from the graph without being written");
  NodeId end = graph.end_id();
  stored_.resize(end, kNoNode);
  tallies_.resize(end);
  for (NodeId id = graph.first_id(); id < end; ++id) tally(graph.at(id), id);

  auto clusters = plan_clusters(graph, finished, options_.cluster_target_bytes);
  uint64_t first_cluster = layout_.clusters + 1;
  if (layout_.clusters + clusters.size() > kMaxClusterId)
    throw StoreError(path_ + ": too many clusters for the format");
  for (size_t c = 0; c < clusters.size(); ++c)
    for (size_t slot = 0; slot < clusters[c].size(); ++slot)
      stored_[clusters[c][slot]] = stored_id(first_cluster + c, slot);

  db_->exec("BEGIN");
  std::vector<const Node*> nodes;
  for (size_t c = 0; c < clusters.size(); ++c) {
    nodes.clear();
    for (NodeId id : clusters[c]) nodes.push_back(&graph.at(id));
    std::string blob = encode_cluster(first_cluster + c, nodes, IdRemap{&stored_});
    insert_->bind(1, static_cast<int64_t>(first_cluster + c))
        .bind(2, static_cast<int64_t>(nodes.size()))
        .bind_blob(3, blob);
    insert_->step();
    insert_->reset();
  }
  db_->exec("COMMIT");
  layout_.clusters += clusters.size();
  layout_.nodes += graph.size();
  graph.release();
}

NodeId StoreWriter::written(NodeId graph_id) const {
  if (graph_id >= stored_.size() || stored_[graph_id] == kNoNode)
    throw StoreError(path_ + ": node " + std::to_string(graph_id) + " was never written");
  return stored_[graph_id];
}

NodeCounts StoreWriter::counts(NodeId root) const {
  written(root);
  NodeCounts c = totals_;
  c.terminal_instanced = tallies_[root].terminals;
  c.depth = tallies_[root].depth;
  return c;
}

void StoreWriter::finish(const Scene& scene) {
  Edge root = scene.root;
  root.child = written(root.child);
  db_->exec("BEGIN");
  {
    Statement put(*db_, "INSERT INTO meta(key, value) VALUES(?, ?)");
    for (const auto& [key, value] : meta_rows(scene, root, layout_)) {
      put.bind_text(1, key).bind_blob(2, value);
      put.step();
      put.reset();
    }
  }
  db_->exec("COMMIT");
  insert_.reset();  // statements go before their connection
  db_->close();
}

}  // namespace boxwood

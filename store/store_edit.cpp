#include "store/store_edit.h"

#include <cmath>
#include <map>
#include <set>

#include "core/graph_stats.h"
#include "store/format.h"
#include "store/meta.h"
#include "store/record.h"
#include "store/sqlite_db.h"
#include "store/store_error.h"

namespace boxwood {

namespace {

[[noreturn]] void fail(EditError::Kind k, const std::string& message) {
  throw EditError(k, message);
}

std::string id_text(NodeId id) {
  return std::to_string(id);
}

// A deleted node's slot: an interior node without edges (nothing else is one;
// the editor never lets a live node lose its last edge).
bool is_tombstone(const Node& n) {
  return n.kind == NodeKind::Interior && n.children.empty();
}

Affine invert(const Affine& a, const char* what) {
  std::optional<Affine> inv = a.inverse();
  if (!inv || !a.is_finite())
    fail(EditError::Kind::Invalid, std::string(what) + " is singular or not finite");
  return *inv;
}

// The box, centred in the node's frame, that holds every child's box, and a
// summary of the children's summaries (a plain mean: resolution clipping only
// needs a fair stand-in).
void fit(Node& n) {
  Vec3 h{0, 0, 0}, normal{0, 0, 0}, albedo{0, 0, 0};
  double coverage = 0;
  for (const Edge& e : n.children) {
    Affine to_parent = invert(e.to_child, "an edge's map");
    Vec3 c = e.child_half;
    for (int i = 0; i < 8; ++i)
      h = vmax(h,
               abs(to_parent.point({i & 1 ? c.x : -c.x, i & 2 ? c.y : -c.y, i & 4 ? c.z : -c.z})));
    normal += normalize(e.to_child.transpose_vector(e.child_summary.normal));
    albedo += e.child_summary.albedo;
    coverage += e.child_summary.coverage;
  }
  // A few ulps of room: the corners were mapped with rounding.
  n.half = h + abs(h) * 1e-12;
  double k = static_cast<double>(n.children.size());
  n.summary = {length(normal) > 0 ? normalize(normal) : Vec3{0, 0, 1}, albedo / k, coverage / k};
}

bool same(const Vec3& a, const Vec3& b) {
  return a.x == b.x && a.y == b.y && a.z == b.z;
}
bool same(const Summary& a, const Summary& b) {
  return same(a.normal, b.normal) && same(a.albedo, b.albedo) && a.coverage == b.coverage;
}

}  // namespace

// One edit: the clusters it has read (decoded), those it changed, the scene's
// meta, and the root edge; commit() writes them all in the open transaction.
class StoreEditor::Txn {
 public:
  Txn(Database& db, const std::string& path) : db_(db), path_(path) {
    std::map<std::string, std::string> rows;
    Statement s(db_, "SELECT key, value FROM meta");
    while (s.step()) rows[std::string(s.column_blob(0))] = std::string(s.column_blob(1));
    scene_ = scene_from_meta(rows, path_, &layout_);
    root_ = scene_.root;
  }

  const Scene& scene() const { return scene_; }
  Edge& root() { return root_; }

  Node& at(NodeId id) {
    std::vector<Node>* c = cluster(cluster_of(id));
    if (!c || slot_of(id) >= c->size() || is_tombstone((*c)[slot_of(id)]))
      fail(EditError::Kind::NotFound, "no node " + id_text(id));
    return (*c)[slot_of(id)];
  }
  Node& changed(NodeId id) {
    Node& n = at(id);
    dirty_.insert(cluster_of(id));
    return n;
  }

  NodeId add(Node n) {
    uint64_t c = next_cluster();
    clusters_[c] = {std::move(n)};
    dirty_.insert(c);
    fresh_.insert(c);
    layout_.clusters++;
    layout_.nodes++;
    return stored_id(c, 0);
  }

  // Every (parent, edge index) whose edge leads to `child`. Reads every cluster.
  std::vector<std::pair<NodeId, size_t>> parents(NodeId child) {
    load_all();
    std::vector<std::pair<NodeId, size_t>> out;
    for (auto& [c, nodes] : clusters_)
      for (size_t slot = 0; slot < nodes.size(); ++slot)
        for (size_t i = 0; i < nodes[slot].children.size(); ++i)
          if (nodes[slot].children.id(i) == child) out.push_back({stored_id(c, slot), i});
    return out;
  }

  // True when `to` is `from` or below it.
  bool reaches(NodeId from, NodeId to) {
    std::set<NodeId> seen;
    std::vector<NodeId> stack{from};
    while (!stack.empty()) {
      NodeId id = stack.back();
      stack.pop_back();
      if (id == to) return true;
      if (!seen.insert(id).second) continue;
      const ChildBlocks& children = at(id).children;
      for (size_t i = 0; i < children.size(); ++i) stack.push_back(children.id(i));
    }
    return false;
  }

  // After node `id`'s edges changed: its box and summary, then the copies of
  // them in every edge above, up to the root edge.
  void refit(NodeId id) {
    Node& n = changed(id);
    if (n.kind != NodeKind::Interior) return;
    Vec3 half = n.half;
    Summary summary = n.summary;
    fit(n);
    if (same(half, n.half) && same(summary, n.summary)) return;
    Vec3 h = n.half;
    Summary s = n.summary;
    if (root_.child == id) {
      root_.child_half = h;
      root_.child_summary = s;
    }
    for (auto [parent, i] : parents(id)) {
      ChildBlocks& children = changed(parent).children;
      Edge e = children[i];
      e.child_half = h;
      e.child_summary = s;
      children.set(i, e);
      refit(parent);
    }
  }

  void commit() {
    for (uint64_t c : dirty_) {
      std::vector<const Node*> ptrs;
      for (const Node& n : clusters_[c]) ptrs.push_back(&n);
      std::string blob = encode_cluster(c, ptrs);
      Statement s(db_, fresh_.count(c) ? "INSERT INTO clusters(nodes, data, id) VALUES(?, ?, ?)"
                                       : "UPDATE clusters SET nodes = ?, data = ? WHERE id = ?");
      s.bind(1, static_cast<int64_t>(ptrs.size()))
          .bind_blob(2, blob)
          .bind(3, static_cast<int64_t>(c));
      s.step();
    }
    // Recount through this transaction's view of the nodes.
    struct TxnNodes final : NodeSource {
      Txn& t;
      explicit TxnNodes(Txn& txn) : t(txn) {}
      NodePtr get(NodeId id) override { return std::make_shared<const Node>(t.at(id)); }
    } view(*this);
    uint64_t merged = scene_.counts.merged;
    scene_.counts = count_nodes(view, root_.child);
    scene_.counts.merged = merged;
    scene_.generation++;
    scene_.root = root_;
    Statement put(db_, "INSERT OR REPLACE INTO meta(key, value) VALUES(?, ?)");
    for (const auto& [key, value] : meta_rows(scene_, root_, layout_)) {
      if (key != "root" && key != "counts" && key != "generation" && key != "clusters" &&
          key != "nodes")
        continue;
      put.bind_text(1, key).bind_blob(2, value);
      put.step();
      put.reset();
    }
  }

 private:
  std::vector<Node>* cluster(uint64_t c) {
    if (auto it = clusters_.find(c); it != clusters_.end()) return &it->second;
    Statement s(db_, "SELECT data FROM clusters WHERE id = ?");
    s.bind(1, static_cast<int64_t>(c));
    if (!s.step()) return nullptr;
    std::string what = path_ + ": cluster " + std::to_string(c);
    return &(clusters_[c] = decode_cluster(c, s.column_blob(0), what));
  }
  void load_all() {
    if (all_loaded_) return;
    std::vector<uint64_t> ids;
    Statement s(db_, "SELECT id FROM clusters");
    while (s.step()) ids.push_back(static_cast<uint64_t>(s.column_int64(0)));
    for (uint64_t c : ids) cluster(c);
    all_loaded_ = true;
  }
  uint64_t next_cluster() {
    Statement s(db_, "SELECT coalesce(max(id), 0) FROM clusters");
    s.step();
    uint64_t c = static_cast<uint64_t>(s.column_int64(0)) + 1;
    for (uint64_t f : fresh_) c = std::max(c, f + 1);
    if (c > kMaxClusterId)
      fail(EditError::Kind::Conflict, "the store has no room for more clusters");
    return c;
  }

  Database& db_;
  std::string path_;
  Scene scene_;
  StoreLayout layout_;
  Edge root_;
  std::map<uint64_t, std::vector<Node>> clusters_;
  std::set<uint64_t> dirty_, fresh_;
  bool all_loaded_ = false;
};

StoreEditor::StoreEditor(const std::string& path)
    : path_(path), db_(std::make_unique<Database>(path, OpenMode::ReadWrite)) {
  db_->exec("BEGIN");
  Txn check(*db_, path_);  // throws StoreError when it is not a store of this format
  db_->exec("ROLLBACK");
}

StoreEditor::~StoreEditor() = default;

template <class Fn>
auto StoreEditor::edit(Fn&& fn) {
  db_->exec("BEGIN IMMEDIATE");
  try {
    Txn t(*db_, path_);
    auto result = fn(t);
    t.commit();
    db_->exec("COMMIT");
    return result;
  } catch (...) {
    db_->exec("ROLLBACK");
    throw;
  }
}

Node StoreEditor::node(NodeId id) {
  db_->exec("BEGIN");
  try {
    Txn t(*db_, path_);
    Node n = t.at(id);
    db_->exec("ROLLBACK");
    return n;
  } catch (...) {
    db_->exec("ROLLBACK");
    throw;
  }
}

Edge StoreEditor::root() {
  db_->exec("BEGIN");
  Txn t(*db_, path_);
  Edge e = t.root();
  db_->exec("ROLLBACK");
  return e;
}

uint64_t StoreEditor::generation() {
  db_->exec("BEGIN");
  Txn t(*db_, path_);
  uint64_t g = t.scene().generation;
  db_->exec("ROLLBACK");
  return g;
}

NodeId StoreEditor::create_node(const Node& spec) {
  return edit([&](Txn& t) {
    Node n;
    n.kind = spec.kind;
    if (spec.kind == NodeKind::Terminal) {
      Vec3 h = spec.half;
      int zeros = (h.x == 0) + (h.y == 0) + (h.z == 0);
      if (!is_finite(h) || h.x < 0 || h.y < 0 || h.z < 0 || zeros > 1)
        fail(EditError::Kind::Invalid,
             "a terminal's half extents must be finite, >= 0, at most one 0");
      if (!is_finite(spec.normal) || length(spec.normal) == 0)
        fail(EditError::Kind::Invalid, "a terminal needs a finite, non-zero normal");
      if (spec.material >= t.scene().materials.size())
        fail(EditError::Kind::Invalid, "no material " + std::to_string(spec.material) +
                                           " (the scene has " +
                                           std::to_string(t.scene().materials.size()) + ")");
      n.half = h;
      n.normal = normalize(spec.normal);
      n.material = spec.material;
      n.summary = {n.normal, t.scene().materials[n.material].diffuse, 1};
    } else if (spec.kind == NodeKind::Interior) {
      if (spec.children.empty())
        fail(EditError::Kind::Invalid, "an interior node needs at least one edge");
      for (const Edge& e : spec.children) {
        const Node& child = t.at(e.child);
        invert(e.to_child, "an edge's map");
        n.children.push_back({e.to_child, e.child, child.half, child.summary});
      }
      fit(n);
    } else {
      fail(EditError::Kind::Invalid, "only terminal and interior nodes can be created");
    }
    return t.add(std::move(n));
  });
}

size_t StoreEditor::add_edge(NodeId parent, NodeId child, const Affine& to_child) {
  return edit([&](Txn& t) {
    invert(to_child, "the edge's map");
    Node& p = t.at(parent);
    if (p.kind != NodeKind::Interior)
      fail(EditError::Kind::Invalid, "node " + id_text(parent) + " is not an interior node");
    const Node& c = t.at(child);
    if (t.reaches(child, parent))
      fail(EditError::Kind::Conflict,
           "an edge " + id_text(parent) + " -> " + id_text(child) + " would make a cycle");
    Edge e{to_child, child, c.half, c.summary};
    Node& pw = t.changed(parent);
    pw.children.push_back(e);
    t.refit(parent);
    return t.at(parent).children.size() - 1;
  });
}

namespace {
void check_index(const Node& n, NodeId id, size_t index) {
  if (index >= n.children.size())
    fail(EditError::Kind::NotFound,
         "node " + id_text(id) + " has no edge " + std::to_string(index));
}
}  // namespace

void StoreEditor::set_edge(NodeId parent, size_t index, const Affine& to_child) {
  edit([&](Txn& t) {
    invert(to_child, "the edge's map");
    check_index(t.at(parent), parent, index);
    ChildBlocks& children = t.changed(parent).children;
    Edge e = children[index];
    e.to_child = to_child;
    children.set(index, e);
    t.refit(parent);
    return 0;
  });
}

void StoreEditor::remove_edge(NodeId parent, size_t index) {
  edit([&](Txn& t) {
    Node& p = t.at(parent);
    check_index(p, parent, index);
    if (p.children.size() == 1)
      fail(EditError::Kind::Conflict,
           "node " + id_text(parent) + " would have no edge left: delete the edge to it instead");
    t.changed(parent).children.erase(index);
    t.refit(parent);
    return 0;
  });
}

void StoreEditor::transform_node(NodeId id, const Affine& place) {
  edit([&](Txn& t) {
    Affine undo = invert(place, "the transform");
    t.at(id);
    if (t.root().child == id) t.root().to_child = compose(undo, t.root().to_child);
    for (auto [parent, i] : t.parents(id)) {
      ChildBlocks& children = t.changed(parent).children;
      Edge e = children[i];
      e.to_child = compose(undo, e.to_child);
      children.set(i, e);
      t.refit(parent);
    }
    return 0;
  });
}

void StoreEditor::set_material(NodeId id, uint32_t material) {
  edit([&](Txn& t) {
    if (t.at(id).kind != NodeKind::Terminal)
      fail(EditError::Kind::Invalid, "node " + id_text(id) + " is not a terminal");
    if (material >= t.scene().materials.size())
      fail(EditError::Kind::Invalid, "no material " + std::to_string(material));
    t.changed(id).material = material;
    return 0;
  });
}

void StoreEditor::delete_node(NodeId id) {
  edit([&](Txn& t) {
    t.at(id);
    if (t.root().child == id) fail(EditError::Kind::Conflict, "the root node cannot be deleted");
    size_t refs = t.parents(id).size();
    if (refs > 0)
      fail(EditError::Kind::Conflict, "node " + id_text(id) + " is still the child of " +
                                          std::to_string(refs) + " edge(s): delete those first");
    t.changed(id) = Node{};  // the slot stays, empty
    return 0;
  });
}

}  // namespace boxwood

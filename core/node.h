// The hierarchy: every node is a box in its own frame; its children sit in
// child blocks (core/child_blocks.h) that carry the parent→child maps. Child
// descriptions hold no placement, so one node can be shared under many
// parents: the hierarchy is a DAG.
#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include "core/affine.h"
#include "core/box.h"
#include "core/child_blocks.h"
#include "core/face_array.h"

namespace boxwood {

enum class NodeKind : uint8_t { Interior = 0, Terminal = 1, Deferred = 2 };

// What a terminal's data is, and so how a ray meets it (core/terminal.h).
enum class TerminalKind : uint8_t {
  // The box is the surface: a flat box is its rectangle cut by `bounds` (the
  // paper's figure 7), exact; a box with volume is a point-box.
  Box = 0,
  // A flat box whose shading normal varies over it: `params` holds the
  // normal plane (interpolated vertex normals, core/terminal.h).
  NormalPlane = 1,
  // A VDB level set's block of leaves; each surface cell is a point-box
  // (`params`: core/vdb_surface.h).
  VoxelCells = 2,
  // A VDB fog volume's block of density: a medium, not a surface (core/vdb_fog.h).
  FogBrick = 3,
  // Many flat boxes, each in its own frame: a mesh leaf's faces (`faces`,
  // core/face_array.h).
  FaceArray = 4,
};
constexpr int kTerminalKinds = 5;

struct Node {
  NodeKind kind = NodeKind::Interior;
  Vec3 half;  // the box: faces at ±half
  Summary summary;

  // Interior. When `inline_children` is not empty it holds the children
  // themselves, parallel to `children` (an expansion's children exist only as
  // part of it); otherwise children are fetched by id.
  ChildBlocks children;
  std::vector<Node> inline_children;

  // Terminal: which kind, the surface's normal (the data's, not the box's),
  // its material and, for a flat box, extra bounds that cut the rectangle to a
  // polygon; `params` holds what the kind needs beyond that, `faces` a face
  // array's faces.
  TerminalKind terminal = TerminalKind::Box;
  Vec3 normal{0, 0, 1};
  uint32_t material = 0;
  std::vector<HalfPlane> bounds;
  FaceArray faces;

  // Deferred: resolved by the working set through expander `expander` with
  // `params` (a patch, a grid node, a generator). A search may stop at a
  // deferred node smaller than its tolerance and take it for a point-box with
  // `summary.normal` and `material`.
  uint32_t expander = 0;
  std::vector<double> params;
};

// Puts `child` under `parent` inline (an expansion's children): its id is
// derived_id(child) when it is deferred, so equal descriptions share one
// cached expansion.
void add_inline_child(Node& parent, Node child, const Affine& to_child);

using NodePtr = std::shared_ptr<const Node>;
class MemoryGraph;

// Memory a node occupies, what a working set's byte budget counts.
size_t node_bytes(const Node& n);

// What a working set reports (all zero for a graph held wholly in memory).
struct CacheCounters {
  uint64_t hits = 0, misses = 0, evictions = 0;
  uint64_t store_reads = 0, store_bytes = 0, expansions = 0;
  uint64_t expand_ns = 0;  // time inside expanders, summed over threads
  uint64_t resident_bytes = 0, peak_bytes = 0, budget_bytes = 0;
};

// Where nodes come from. Rendering holds a NodePtr while it uses a node, which
// pins it; a source may evict whatever nobody holds.
class NodeSource {
 public:
  virtual ~NodeSource() = default;
  // The node with this id; throws std::runtime_error if it cannot be had.
  virtual NodePtr get(NodeId id) = 0;
  // The expansion of a deferred node (itself an interior or terminal node);
  // `id` is the key it may be cached under (derived_id for inline children).
  virtual NodePtr expand(NodeId id, const Node& deferred);
  // Whether expansions are kept for later rays, so that a search may hold on
  // to one across rays; when not, each ray must expand its own (the baseline
  // of --discard-expansions, and of a source with no working set).
  virtual bool keeps_expansions() const { return false; }
  // A search holding on to an expansion across rays (core/patch_search.h)
  // reports each access it served itself, so that the access trace records it
  // as though it had come through expand(); add_reuses() then adds them to
  // the hit count, in one step per search.
  virtual void note_reuse(NodeId /*id*/, const Node& /*expansion*/) {}
  virtual void add_reuses(uint64_t /*n*/) {}
  virtual CacheCounters cache_counters() const { return {}; }
  // The graph whose nodes get() hands out as they are, unpinned and for as
  // long as this source lives, if there is one: a search may then read them
  // in place, with no virtual call and no NodePtr per child (what get() would
  // count or trace for such a node is nothing).
  virtual const MemoryGraph* resident_graph() const { return nullptr; }
};

// All nodes in memory, ids being indices. Handing out a node costs no atomic
// reference count: the graph outlives every render that uses it.
class MemoryGraph final : public NodeSource {
 public:
  // Node `id`; throws std::runtime_error when it is not held.
  const Node& node(NodeId id) const {
    if (id - first_ >= nodes_.size()) missing(id);  // ids below first_ wrap around
    return nodes_[id - first_];
  }
  NodeId add(Node n) {
    nodes_.push_back(std::move(n));
    return first_ + nodes_.size() - 1;
  }
  Node& at(NodeId id) { return nodes_.at(id - first_); }
  const Node& at(NodeId id) const { return nodes_.at(id - first_); }
  size_t size() const { return nodes_.size(); }  // nodes held
  NodePtr get(NodeId id) override;
  const MemoryGraph* resident_graph() const override { return this; }

  // The ids held are first_id() .. end_id()-1. A streaming build (GraphSink)
  // writes the nodes out and releases them; the numbering goes on.
  NodeId first_id() const { return first_; }
  NodeId end_id() const { return first_ + nodes_.size(); }
  void release() {
    first_ = end_id();
    std::vector<Node>().swap(nodes_);
  }

 private:
  [[noreturn]] static void missing(NodeId id);
  std::vector<Node> nodes_;
  NodeId first_ = 0;
};

}  // namespace boxwood

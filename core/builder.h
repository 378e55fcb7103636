// Builds a hierarchy in memory, bottom-up. A built piece is a Part: its node and
// the map from the piece's own definition frame (where its author placed
// things) into the node's frame (where its box is centred). Placing a part
// under a group only writes an edge, so a part placed many times is stored once.
#pragma once
#include <span>
#include <vector>

#include "core/affine_long.h"
#include "core/material.h"
#include "core/node.h"
#include "core/scene.h"

namespace boxwood {

struct Part {
  NodeId node = kNoNode;
  Affine def_to_node;
  Vec3 half;
  Summary summary;
  double area = 0;  // surface area below, in the node's frame (for summaries)
};

struct Placed {
  Part part;
  Affine place;  // the part's definition frame → the group's definition frame
};

// A flat face not yet in any node: a polygon's terminal (flat in its plane
// z = 0, summary filled in), the map from its definition frame into its frame
// and its area. A face array holds many without a node each.
struct FaceItem {
  Node node;
  Affine def_to_node;
  double area = 0;
};

struct PlacedFace {
  const FaceItem* face;
  Affine place;  // the face's definition frame → the array's definition frame
};

// A streaming build (store/ writes one): told that a piece is finished, it
// takes every node the graph holds, writes them out and releases them from the
// graph, so that a scene larger than memory can be built. A node only refers to
// nodes built before it, so nothing taken refers to what is still to come.
class GraphSink {
 public:
  virtual ~GraphSink() = default;
  // Takes every node `graph` holds; `finished` is one of them, the top of a
  // piece that is now complete.
  virtual void flush(MemoryGraph& graph, NodeId finished) = 0;
  // Counts over what was taken, for the tree below `root`.
  virtual NodeCounts counts(NodeId root) const = 0;
};

// Where a built node goes: appended to the graph (the default), or moved into
// `*node`, which the caller appends later as node `id`. A parallel build fills
// slots in any order and appends them in id order, so ids and edges never
// depend on the schedule (scenes/auto_hierarchy.cpp). Building into a slot
// touches no shared state, so different slots may be filled at once.
struct NodeSlot {
  Node* node = nullptr;
  NodeId id = kNoNode;
};

class GraphBuilder {
 public:
  GraphBuilder(MemoryGraph& graph, const std::vector<Material>& materials)
      : graph_(graph), materials_(materials) {}

  // A w×h rectangle in the plane z = 0, centred at the origin, normal +z.
  Part rect(double w, double h, uint32_t material);
  // A convex planar polygon through the points in order; the normal follows
  // the right-hand rule. Throws std::invalid_argument when it is degenerate,
  // not planar or not convex.
  // `widen`: see polygon_node.
  Part polygon(std::span<const Vec3> points, uint32_t material, double widen = 0);
  // A terminal point-box: a solid box of the given half-size at `centre`
  // whose surface has normal `normal`.
  Part point_box(Vec3 centre, Vec3 half, Vec3 normal, uint32_t material);
  // A terminal carrying data of its own (a fog brick): its box is n.half
  // centred at `centre` of its definition frame.
  Part terminal_box(Node n, Vec3 centre, double area);
  // A closed w×d×h cuboid centred at the origin, outward normals; its opposite
  // faces share one rectangle node.
  Part cuboid(Vec3 size, uint32_t material);
  // A deferred node (expanded on demand), placed by `def_to_node`; its summary
  // normal is the caller's, its albedo its material's.
  Part deferred(Node n, const Affine& def_to_node, double area);
  // A group of placed parts. Throws std::invalid_argument for an empty group
  // or a singular or non-finite placement.
  Part group(std::span<const Placed> children);
  // A group whose box is [lo, hi] in its definition frame instead of the hull
  // of its children's boxes: a tighter box (around the points of the surfaces
  // below, as mesh hierarchies make) that the caller vouches contains them.
  Part group(std::span<const Placed> children, Vec3 lo, Vec3 hi, NodeSlot at = {});

  // A convex planar polygon as a face for a face array (as polygon(), but
  // added to no graph). Throws std::invalid_argument as polygon() does.
  FaceItem face(std::span<const Vec3> points, uint32_t material, double widen = 0) const;
  // A face as a node of its own (a polygon terminal).
  Part add_face(FaceItem face, NodeSlot at = {});
  // A face array of the placed faces (at least one), its box [lo, hi] in its
  // definition frame (which the caller vouches holds them). Its summary is
  // the one group() would give the faces as nodes.
  // Faces are held in single precision, each widened by face_reach of the
  // array's box (core/face_array.h).
  Part face_array(std::span<const PlacedFace> faces, Vec3 lo, Vec3 hi, NodeSlot at = {});

  // The id the next node added will have, and nodes added in order (those
  // built into slots, NodeSlot).
  NodeId next_id() const { return graph_.end_id(); }
  void add_nodes(std::vector<Node> nodes);

  // The edge that puts `root` (placed by `place` in the world) under the world.
  Edge root_edge(const Part& root, const Affine& place = Affine::identity()) const;

  // The map from a parent node's frame to a child's: `place` puts the child's
  // definition frame in the parent's; composed in extended precision and
  // rounded once. Throws std::invalid_argument for a singular or non-finite
  // placement.
  static Affine child_map(const Affine& child_def_to_node, const Affine& parent_node_to_def,
                          const Affine& place);
  // The same, given `place`'s inverse in extended precision (checked by
  // check_place): what maps of many children under one placement share.
  static Affine child_map(const Affine& child_def_to_node, const Affine& parent_node_to_def,
                          const AffineLong& place_inverse);
  static AffineLong check_place(const Affine& place);

  // Streams to `sink` at each checkpoint (nullptr: the graph keeps everything).
  void set_sink(GraphSink* sink) { sink_ = sink; }
  // Whether this build is written out (a store) rather than kept for a render:
  // what would be loaded lazily is then made now.
  bool streaming() const { return sink_ != nullptr; }
  // `p` is finished: a streaming build writes out everything built so far. A
  // node is final once built, so any moment would do; checkpoints after whole
  // pieces let the sink lay each piece out together. Without a sink, a no-op.
  void checkpoint(const Part& p) {
    if (sink_) sink_->flush(graph_, p.node);
  }

 private:
  Part terminal(Node n, double area);
  // A terminal's kind and summary, as every terminal gets them.
  Node terminal_node(Node n, double area) const;
  // Area-weighted normal and albedo sums of children, into a summary.
  struct SummarySum;
  // Adds a node whose box is centred at `centre` of its definition frame, its
  // summary from `sum`.
  Part add_centred(Node n, Vec3 centre, const SummarySum& sum, NodeSlot at = {});
  NodeId put(Node n, NodeSlot at);
  struct SummarySum {
    Vec3 normal{0, 0, 0};
    Color albedo{0, 0, 0};
    double area = 0;
    void add(const Affine& to_child, const Summary& child, double child_area);
    Summary summary(Vec3 half) const;
  };
  Edge edge_to(const Part& child, const Affine& parent_node_to_def, const Affine& place) const;

  MemoryGraph& graph_;
  const std::vector<Material>& materials_;
  GraphSink* sink_ = nullptr;
};

// Box corners of `half` under `a`, as an axis-aligned box (min, max).
void transformed_bounds(const Affine& a, Vec3 half, Vec3* lo, Vec3* hi);

}  // namespace boxwood

#include "core/graph_stats.h"

#include <stdexcept>
#include <unordered_map>

#include "core/builder.h"

namespace boxwood {

namespace {

struct Tally {
  uint64_t terminals = 0;  // instanced terminal leaves below, saturating
  int depth = 0;
  bool done = false;
};

uint64_t saturating_add(uint64_t a, uint64_t b) { return a + b < a ? ~uint64_t{0} : a + b; }

struct Counter {
  NodeSource& nodes;
  std::unordered_map<NodeId, Tally> seen;
  NodeCounts counts;

  const Tally& walk(NodeId id, int level) {
    auto [it, fresh] = seen.try_emplace(id);
    if (!fresh) {
      if (!it->second.done) throw std::runtime_error("the hierarchy has a cycle");
      return it->second;
    }
    if (level > 100000) throw std::runtime_error("the hierarchy is too deep");
    NodePtr n = nodes.get(id);
    counts.stored++;
    counts.bytes += node_bytes(*n);
    Tally t;
    if (n->kind == NodeKind::Terminal) {
      counts.terminal_stored++;
      t.terminals = 1;
    }
    for (const Edge& e : n->edges) {
      counts.edges++;
      const Tally& c = walk(e.child, level + 1);
      t.terminals = saturating_add(t.terminals, c.terminals);
      t.depth = std::max(t.depth, c.depth + 1);
    }
    t.done = true;
    Tally& slot = seen[id];  // re-find: the map may have rehashed
    slot = t;
    return slot;
  }
};

}  // namespace

NodeCounts count_nodes(NodeSource& nodes, NodeId root) {
  Counter c{nodes, {}, {}};
  const Tally& t = c.walk(root, 0);
  c.counts.terminal_instanced = t.terminals;
  c.counts.depth = t.depth;
  return c.counts;
}

void scene_bounds(const Scene& scene, Vec3* lo, Vec3* hi) {
  auto world = scene.root.to_child.inverse();
  if (!world) throw std::runtime_error("the root transform is singular");
  transformed_bounds(*world, scene.root.child_half, lo, hi);
}

}  // namespace boxwood

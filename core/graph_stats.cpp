#include "core/graph_stats.h"

#include <stdexcept>
#include <unordered_map>

#include "core/builder.h"
#include "core/terminal.h"

namespace boxwood {

namespace {

struct Tally {
  uint64_t terminals = 0;  // instanced terminal leaves below, saturating
  int depth = 0;
  bool done = false;
};

uint64_t saturating_add(uint64_t a, uint64_t b) {
  return a + b < a ? ~uint64_t{0} : a + b;
}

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
      counts.terminal_stored += terminal_surface_count(*n);
      t.terminals = terminal_surface_count(*n);
    }
    for (size_t i = 0; i < n->children.size(); ++i) {
      counts.edges++;
      const Tally& c = walk(n->children.id(i), level + 1);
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

#include "core/node.h"

#include "core/expander.h"

#include <stdexcept>
#include <string>

namespace boxwood {

size_t node_bytes(const Node& n) {
  size_t b = sizeof(Node) + n.children.bytes() + n.faces.bytes() +
             n.bounds.capacity() * sizeof(HalfPlane) + n.params.capacity() * sizeof(double) +
             (n.inline_children.capacity() - n.inline_children.size()) * sizeof(Node);
  for (const Node& c : n.inline_children) b += node_bytes(c);
  return b;
}

void add_inline_child(Node& parent, Node child, const Affine& to_child) {
  NodeId id = child.kind == NodeKind::Deferred ? derived_id(child) : kNoNode;
  parent.children.push_back({to_child, id, child.half, child.summary});
  parent.inline_children.push_back(std::move(child));
}

NodePtr NodeSource::expand(NodeId, const Node& deferred) {
  return expand_uncached(deferred);
}

void MemoryGraph::missing(NodeId id) {
  throw std::runtime_error("node " + std::to_string(id) + " missing");
}

NodePtr MemoryGraph::get(NodeId id) {
  return NodePtr(NodePtr{}, &node(id));  // aliasing, no control block
}

}  // namespace boxwood

#include "core/node.h"

#include <stdexcept>
#include <string>

namespace boxwood {

size_t node_bytes(const Node& n) {
  return sizeof(Node) + n.edges.capacity() * sizeof(Edge) +
         n.bounds.capacity() * sizeof(HalfPlane) + n.params.capacity() * sizeof(double);
}

NodePtr NodeSource::expand(NodeId id, const Node&) {
  throw std::runtime_error("node " + std::to_string(id) + " is deferred but no expander is set");
}

NodePtr MemoryGraph::get(NodeId id) {
  if (id >= nodes_.size()) throw std::runtime_error("node " + std::to_string(id) + " missing");
  return NodePtr(NodePtr{}, &nodes_[id]);  // aliasing, no control block
}

}  // namespace boxwood

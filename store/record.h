// The binary encoding of nodes, edges and clusters (docs/STORE.md). Doubles
// are stored by their bit patterns, so a decoded node equals the encoded one
// exactly; decoding is bounds-checked and throws StoreError on bad data.
#pragma once
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/node.h"
#include "store/bytes.h"

namespace boxwood {

// How an edge's child id is written: as it is, or through a table indexed by
// the id (a writer numbering a graph's nodes by their places in the store).
struct IdRemap {
  const std::vector<NodeId>* table = nullptr;
  NodeId operator()(NodeId id) const { return table ? (*table)[id] : id; }
};

// Throws StoreError for what the format cannot hold (inline children: an
// expansion's, which are never stored).
void encode_node(const Node& n, ByteWriter& out, IdRemap remap = {});
// The record's size with its child ids written as they are.
size_t encoded_size(const Node& n);
Node decode_node(ByteReader& in);

void encode_edge(const Edge& e, ByteWriter& out, IdRemap remap = {});
Edge decode_edge(ByteReader& in);

// A cluster blob: the records in slot order and a checksum over them and the
// cluster id. `what` names the cluster in messages.
std::string encode_cluster(uint64_t cluster_id, std::span<const Node* const> nodes,
                           IdRemap remap = {});
std::vector<Node> decode_cluster(uint64_t cluster_id, std::string_view blob, std::string_view what);

// The root edge as meta.root holds it: an edge and its checksum.
std::string encode_root(const Edge& root);
Edge decode_root(std::string_view blob, std::string_view what);

}  // namespace boxwood

// The structure editor's writes to a store (docs/STORE.md, "Editing"). Every
// call is one SQLite transaction that rewrites the clusters it touches, refits
// the boxes above the change (and the edge copies of them) up to the root
// edge, recounts the scene and bumps meta.generation; a failure rolls it all
// back. Node ids stay stable: a changed node keeps its slot, a new node gets a
// new cluster, a deleted one leaves an empty slot behind.
//
// The file is rewritten in place: no one may read it while an edit runs, and
// a reader opened before an edit must be replaced after it (its immutable
// connections assume the file never changes). The server's SceneGuard does
// both.
#pragma once
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

#include "core/scene.h"

namespace boxwood {

class Database;

struct EditError : std::runtime_error {
  enum class Kind { NotFound, Invalid, Conflict };
  EditError(Kind k, const std::string& message) : std::runtime_error(message), kind(k) {}
  Kind kind;
};

class StoreEditor {
 public:
  // Opens the store at `path` for writing; throws StoreError if it is not one.
  explicit StoreEditor(const std::string& path);
  ~StoreEditor();
  StoreEditor(const StoreEditor&) = delete;
  StoreEditor& operator=(const StoreEditor&) = delete;

  // Reads (committed state). Throws EditError(NotFound) for an id that names
  // no stored node (or a deleted one).
  Node node(NodeId id);
  Edge root();
  uint64_t generation();

  // A new node, not yet placed anywhere: a terminal (half, normal, material)
  // or an interior node over existing nodes (its box and summary are computed
  // from its edges). Returns its id.
  NodeId create_node(const Node& n);
  // Edges of interior node `parent`; index is the edge's place in its list.
  size_t add_edge(NodeId parent, NodeId child, const Affine& to_child);
  void set_edge(NodeId parent, size_t index, const Affine& to_child);
  void remove_edge(NodeId parent, size_t index);
  // Moves node `id` by `place` (in its own frame) under every parent, and
  // under the world if it is the root: each edge into it becomes
  // inverse(place) ∘ edge.
  void transform_node(NodeId id, const Affine& place);
  // A terminal's material.
  void set_material(NodeId id, uint32_t material);
  // Only a node no edge refers to (and not the root) can be deleted.
  void delete_node(NodeId id);

 private:
  class Txn;
  template <class Fn>
  auto edit(Fn&& fn);

  std::string path_;
  std::unique_ptr<Database> db_;
};

}  // namespace boxwood

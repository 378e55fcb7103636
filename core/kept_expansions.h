// Expansions a tracer holds on to across rays. Reaching a deferred node
// through the working set takes its stripe's lock, a hash look-up, a move in
// its LRU list and a shared reference count: for a VDB block that neighbouring
// rays reach again and again, from every thread at once, that is most of the
// cost of reaching it. A few slots kept per tracer serve those repeats; each
// is reported to the source as the access it stands for (note_reuse), so
// the access trace and the hit count are what they would have been.
#pragma once
#include <array>
#include <vector>

#include "core/node.h"

namespace boxwood {

class KeptExpansions {
 public:
  KeptExpansions() = default;
  KeptExpansions(const KeptExpansions&) = delete;
  KeptExpansions& operator=(const KeptExpansions&) = delete;
  ~KeptExpansions() { flush(); }

  // The expansion of `deferred` (cached under `id`) from `nodes`, which must
  // keep expansions: a kept one, or nodes.expand's, then kept. It stays valid
  // until end_ray(), whatever is asked for meanwhile.
  const Node& get(NodeSource& nodes, NodeId id, const Node& deferred);
  // After each ray: the expansions its look-ups displaced are let go.
  void end_ray() { released_.clear(); }

 private:
  void flush();

  struct Slot {
    NodeId id = 0;
    NodePtr node;
  };
  static constexpr size_t kSlots = 16;
  std::array<Slot, kSlots> slots_;
  std::vector<NodePtr> released_;  // displaced in this ray: freed at its end
  NodeSource* source_ = nullptr;   // whose expansions the slots hold
  uint64_t reuses_ = 0;            // accesses served here, not yet added to source_'s hits
};

}  // namespace boxwood

#include "core/kept_expansions.h"

#include "base/hash.h"

namespace boxwood {

void KeptExpansions::flush() {
  if (source_ && reuses_) source_->add_reuses(reuses_);
  reuses_ = 0;
}

const Node& KeptExpansions::get(NodeSource& nodes, NodeId id, const Node& deferred) {
  if (source_ != &nodes) {
    flush();
    for (Slot& s : slots_)
      if (s.node) released_.push_back(std::move(s.node));
    source_ = &nodes;
  }
  Slot& s = slots_[mix64(id) & (kSlots - 1)];
  if (s.node && s.id == id) {
    nodes.note_reuse(id, *s.node);
    reuses_++;
    return *s.node;
  }
  if (s.node) released_.push_back(std::move(s.node));
  s.node = nodes.expand(id, deferred);
  s.id = id;
  return *s.node;
}

}  // namespace boxwood

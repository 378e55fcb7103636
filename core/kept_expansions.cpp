#include "core/kept_expansions.h"

#include <cassert>

namespace boxwood {

KeptExpansions::KeptExpansions(size_t slots) : slots_(slots) {
  assert(slots > 0 && (slots & (slots - 1)) == 0);
}

void KeptExpansions::flush() {
  if (source_ && reuses_) source_->add_reuses(reuses_);
  reuses_ = 0;
}

void KeptExpansions::begin(NodeSource& nodes) {
  released_.clear();
  if (source_ != &nodes) {
    flush();
    source_ = &nodes;
    for (Slot& s : slots_) s.node.reset();
  } else if (!nodes.keeps_expansions()) {
    for (Slot& s : slots_) s.node.reset();
  }
}

const Node& KeptExpansions::keep(uint64_t key, const Node& deferred) {
  Slot& s = slot(key);
  if (s.node) released_.push_back(std::move(s.node));
  s.node = source_->expand(key, deferred);
  s.key = key;
  return *s.node;
}

}  // namespace boxwood

// Procedural descriptions expanded only when a ray pierces them: bicubic
// patches, grid nodes, generators. A deferred node names its expander and
// carries its parameters; the working set caches what the expander makes.
#pragma once
#include <cstdint>
#include <memory>

#include "core/node.h"

namespace boxwood {

enum ExpanderId : uint32_t {
  kExpanderBezier = 1,
  kExpanderTree = 2,
  kExpanderVdb = 3,
  kMaxExpanders = 16,
};

class Expander {
 public:
  virtual ~Expander() = default;
  // The node a deferred node stands for: an interior node whose children are
  // inline (they exist only as part of this expansion), or a terminal. Must be a
  // pure function of `deferred`: an expansion redone after an eviction, or on
  // another thread, is then the same, and so is the image.
  virtual Node expand(const Node& deferred) const = 0;
  // True when expanding only reads what the node already is (a grid's node
  // loaded from its file when first pierced) rather than refining a stand-in:
  // such a node is never taken for a point-box under the tolerance, so it
  // renders the same whether it is deferred or was read at build time.
  virtual bool loads_only() const { return false; }
};

// Registration is explicit (a loader registers what its scenes use) and
// idempotent; lookups are lock-free.
void register_expander(uint32_t id, std::shared_ptr<const Expander> e);
// Throws std::runtime_error for an id nobody registered.
const Expander& expander(uint32_t id);

// The id an expansion is cached under: a hash of the expander and its
// parameters, with the top bit set so it never collides with a stored id.
// Equal descriptions share one id, so their expansions are shared too.
NodeId derived_id(const Node& deferred);
constexpr NodeId kDerivedBit = NodeId{1} << 63;

// Expands without caching: what a source with no working set does, and the
// baseline that shows what keeping expansions is worth.
NodePtr expand_uncached(const Node& deferred);

}  // namespace boxwood

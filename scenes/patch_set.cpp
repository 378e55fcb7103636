#include "scenes/patch_set.h"

#include <stdexcept>
#include <vector>

#include "core/patch_expander.h"
#include "scenes/auto_hierarchy.h"

namespace boxwood {

namespace {

// The patches, each built into its box when the hierarchy places it.
class PatchItems final : public HierarchyItems {
 public:
  explicit PatchItems(std::vector<Placed> placed) : placed_(std::move(placed)) {}
  size_t size() const override { return placed_.size(); }
  void points(size_t i, std::vector<Vec3>* out) const override { box_corners(placed_[i], out); }
  Placed make(size_t i) override { return placed_[i]; }

 private:
  std::vector<Placed> placed_;
};

}  // namespace

Part add_patch_set(GraphBuilder& builder, std::span<const BezierPatch> patches, uint32_t material) {
  if (patches.empty()) throw std::invalid_argument("a patch set needs at least one patch");
  register_patch_expander();
  std::vector<Placed> placed;
  for (const BezierPatch& b : patches) placed.push_back({add_patch(builder, b, material), {}});
  if (placed.size() == 1) return placed[0].part;
  PatchItems items(std::move(placed));
  HierarchyOptions o;
  o.branching = 8;  // a few groups of a few patches (measured: docs/ARCHITECTURE.md)
  o.leaf = 4;
  o.full_leaves = false;
  Placed root = build_hierarchy(builder, items, o);
  // The part in the patches' own frame: the root's placement folded into it.
  Part p = root.part;
  p.def_to_node = compose(root.part.def_to_node, *root.place.inverse());
  return p;
}

}  // namespace boxwood

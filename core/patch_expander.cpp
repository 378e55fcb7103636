#include "core/patch_expander.h"

#include <stdexcept>

namespace boxwood {

namespace {

BezierPatch patch_of(const Node& d) {
  if (d.params.size() != 49) throw std::runtime_error("a patch node needs 49 parameters");
  BezierPatch b;
  for (size_t k = 0; k < 16; ++k)
    b.p[k] = {d.params[3 * k], d.params[3 * k + 1], d.params[3 * k + 2]};
  return b;
}

class PatchExpander final : public Expander {
 public:
  Node expand(const Node& d) const override {
    BezierPatch b = patch_of(d);
    int depth = static_cast<int>(d.params[48]) + 1;
    Node out;
    out.kind = NodeKind::Interior;
    out.half = d.half;
    out.summary = d.summary;
    out.material = d.material;
    out.children.reserve(4);
    out.inline_children.reserve(4);
    for (const BezierPatch& sub : split4(b)) {
      OrientedBox box = fit_box(sub);
      Node child = patch_node(transformed(sub, box.to_frame), d.material, depth);
      child.half = box.half;
      if (depth >= kMaxPatchDepth) {
        child.kind = NodeKind::Terminal;
        child.normal = child.summary.normal;
        child.params.clear();
      }
      add_inline_child(out, std::move(child), box.to_frame);
    }
    return out;
  }
};

}  // namespace

Node patch_node(const BezierPatch& patch, uint32_t material, int depth) {
  Node n;
  n.kind = NodeKind::Deferred;
  n.expander = kExpanderBezier;
  n.material = material;
  n.params.reserve(49);
  for (const Vec3& p : patch.p) n.params.insert(n.params.end(), {p.x, p.y, p.z});
  n.params.push_back(depth);
  n.summary.normal = patch_normal(patch, 0.5, 0.5);
  return n;
}

Part add_patch(GraphBuilder& builder, const BezierPatch& patch, uint32_t material) {
  for (const Vec3& p : patch.p)
    if (!is_finite(p)) throw std::invalid_argument("a patch control point is not finite");
  OrientedBox box = fit_box(patch);
  Node n = patch_node(transformed(patch, box.to_frame), material, 0);
  n.half = box.half;
  // The control net's area stands in for the surface's, for summaries.
  double area = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      area +=
          length(cross(patch.at(i + 1, j) - patch.at(i, j), patch.at(i, j + 1) - patch.at(i, j)));
  return builder.deferred(std::move(n), box.to_frame, area);
}

void register_patch_expander() {
  register_expander(kExpanderBezier, std::make_shared<PatchExpander>());
}

}  // namespace boxwood

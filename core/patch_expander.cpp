#include "core/patch_expander.h"

#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <type_traits>

namespace boxwood {

namespace {

static_assert(std::is_trivially_copyable_v<PatchRecord>);

BezierPatch patch_of(const Node& d) {
  if (d.params.size() != 49) throw std::runtime_error("a patch node needs 49 parameters");
  BezierPatch b;
  for (size_t k = 0; k < 16; ++k)
    b.p[k] = {d.params[3 * k], d.params[3 * k + 1], d.params[3 * k + 2]};
  return b;
}

int depth_of(const Node& d) {
  double depth = d.params[48];
  if (!(depth >= 0 && depth <= kMaxPatchDepth) || depth != std::floor(depth))
    throw std::runtime_error("a patch node's depth must be a whole number from 0 to " +
                             std::to_string(kMaxPatchDepth));
  return static_cast<int>(depth);
}

// Floats no greater (no smaller) than x: boxes and bounds rounded outwards.
float round_down(double x) {
  float f = static_cast<float>(x);
  return static_cast<double>(f) > x ? std::nextafter(f, -std::numeric_limits<float>::infinity())
                                    : f;
}
float round_up(double x) {
  float f = static_cast<float>(x);
  return static_cast<double>(f) < x ? std::nextafter(f, std::numeric_limits<float>::infinity()) : f;
}

void store(float out[3], Vec3 p) {
  for (int a = 0; a < 3; ++a) out[a] = static_cast<float>(p[a]);
}
Vec3 load(const float in[3]) {
  return {in[0], in[1], in[2]};
}

// Splits the sub-patch `given` (in its parent's frame; a whole patch is in its
// own already) into the record of its four children.
PatchRecord make_record(const BezierPatch& given, int depth) {
  PatchRecord r{};
  Affine entry = Affine::identity();
  BezierPatch net = given;
  if (depth > 0) {
    entry = fit_box(given).to_frame;
    net = transformed(given, entry);
  }
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 4; ++j)
      r.entry[i][j] = entry.m[static_cast<size_t>(i)][static_cast<size_t>(j)];
  for (size_t k = 0; k < 16; ++k) store(r.net[k], net.p[k]);
  r.depth = static_cast<uint32_t>(depth);
  // From here on the sub-patch is its float control points, so that whatever
  // is derived from it (children, boxes, corners) agrees with what the search
  // evaluates.
  BezierPatch s;
  for (size_t k = 0; k < 16; ++k) s.p[k] = load(r.net[k]);
  r.deviation = round_up(bilinear_deviation(s));
  std::array<BezierPatch, 4> kids = split4(s);
  for (int q = 0; q < kPatchChildren; ++q)
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b)
        store(r.grid[3 * (q / 2 + a) + (q % 2 + b)], kids[q].at(3 * a, 3 * b));
  for (int q = 0; q < kPatchChildren; ++q) {
    const BezierPatch& kid = kids[static_cast<size_t>(q)];
    // The flat piece is the bilinear patch through the stored (rounded)
    // corners: their rounding is part of its deviation.
    double corner_error = 0;
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b)
        corner_error = std::max(corner_error, length(load(r.grid[3 * (q / 2 + a) + (q % 2 + b)]) -
                                                     kid.at(3 * a, 3 * b)));
    r.child_deviation[q] = round_up(bilinear_deviation(kid) + corner_error);
    Vec3 lo{kInfinity, kInfinity, kInfinity}, hi = -lo;
    for (const Vec3& p : kid.p) {
      lo = vmin(lo, p);
      hi = vmax(hi, p);
    }
    // The child's own record holds it rounded in its own frame: widen the box
    // by far more than that rounding.
    double widen = 1e-6 * max_component(hi - lo);
    for (int a = 0; a < 3; ++a) {
      r.lo[a][q] = round_down(lo[a] - widen);
      r.hi[a][q] = round_up(hi[a] + widen);
    }
  }
  return r;
}

class PatchExpander final : public Expander {
 public:
  Node expand(const Node& d) const override {
    return patch_expansion_node(make_record(patch_of(d), depth_of(d)), d.material);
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

Node patch_expansion_node(const PatchRecord& r, uint32_t material) {
  Node n;
  n.kind = NodeKind::Interior;
  n.expander = kExpanderBezier;
  n.material = material;
  n.params.resize(kPatchRecordDoubles);
  std::memcpy(n.params.data(), &r, sizeof r);
  return n;
}

bool is_patch_expansion(const Node& n) {
  return n.kind == NodeKind::Interior && n.expander == kExpanderBezier &&
         n.params.size() == kPatchRecordDoubles;
}

void patch_child_node(const Node& n, int q, Node* out) {
  PatchView v(n);
  BezierPatch kid = quarter(v.surface(), q);
  out->kind = NodeKind::Deferred;
  out->expander = kExpanderBezier;
  out->material = n.material;
  out->params.resize(49);
  for (size_t k = 0; k < 16; ++k)
    for (int a = 0; a < 3; ++a) out->params[3 * k + static_cast<size_t>(a)] = kid.p[k][a];
  out->params[48] = v.depth() + 1;
}

}  // namespace boxwood

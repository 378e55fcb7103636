#include "core/tree_expander.h"
#include "base/hash.h"

#include <array>
#include <map>
#include <mutex>
#include <stdexcept>
#include <tuple>

#include "core/polygon.h"

namespace boxwood {

namespace {

constexpr int kVariants = 3;
constexpr int kBranches = 3;
constexpr double kRadius = 0.05;  // half-width of a trunk segment
constexpr double kShrink = 0.68;  // child branch scale

struct Branch {
  uint32_t seed;
  int depth, variant;
  uint32_t bark, leaf;
};

Branch branch_of(const Node& d) {
  if (d.params.size() != 5) throw std::runtime_error("a tree node needs 5 parameters");
  return {static_cast<uint32_t>(d.params[4]), static_cast<int>(d.params[0]),
          static_cast<int>(d.params[1]), static_cast<uint32_t>(d.params[2]),
          static_cast<uint32_t>(d.params[3])};
}

// Where child i of a branch of this variant sits, in the branch's frame (base at
// the origin, growing along +z to z = 1).
Affine child_place(const Branch& b, int i) {
  uint64_t h = mix64(b.seed * 1000003ull + static_cast<uint64_t>(b.variant) * 31 + i);
  double phi = 120.0 * i + 35.0 * b.variant + static_cast<double>(h % 40);
  double theta = 28.0 + static_cast<double>((h >> 8) % 25);
  return compose(
      Affine::translate({0, 0, 1}),
      compose(Affine::rotate({0, 0, 1}, phi), compose(Affine::rotate({1, 0, 0}, theta),
                                                      Affine::scale({kShrink, kShrink, kShrink}))));
}

Branch child_branch(const Branch& b, int i) {
  Branch c = b;
  c.depth = b.depth - 1;
  c.variant = static_cast<int>(mix64(b.seed + 7ull * b.variant + 13ull * i) % kVariants);
  return c;
}

Affine leaf_place(int k) {
  return compose(Affine::translate({0, 0, 1}),
                 compose(Affine::rotate({0, 0, 1}, 90.0 * k + 20), Affine::rotate({1, 0, 0}, 50)));
}

const std::array<Vec3, 4> kLeaf{{{0, 0, 0}, {0.18, 0, 0.25}, {0, 0, 0.6}, {-0.18, 0, 0.25}}};

struct Bounds {
  Vec3 lo, hi;
  void add(const Affine& a, Vec3 lo_c, Vec3 hi_c) {
    Vec3 l, h;
    transformed_bounds(compose(a, Affine::translate((lo_c + hi_c) / 2)), (hi_c - lo_c) / 2, &l, &h);
    lo = vmin(lo, l);
    hi = vmax(hi, h);
  }
};

// The box of a branch with all below it, in its frame. A pure function of the
// branch, memoised because every expansion asks for its children's.
Bounds branch_bounds(const Branch& b) {
  static std::mutex m;
  static std::map<std::tuple<uint32_t, int, int>, Bounds> memo;
  auto key = std::make_tuple(b.seed, b.depth, b.variant);
  {
    std::lock_guard lock(m);
    if (auto it = memo.find(key); it != memo.end()) return it->second;
  }
  Bounds r{{-kRadius, -kRadius, 0}, {kRadius, kRadius, 1}};
  if (b.depth == 0) {
    Vec3 lo{kInfinity, kInfinity, kInfinity}, hi = -lo;
    for (Vec3 p : kLeaf) lo = vmin(lo, p), hi = vmax(hi, p);
    for (int k = 0; k < 4; ++k) r.add(leaf_place(k), lo, hi);
  } else {
    for (int i = 0; i < kBranches; ++i) {
      Bounds c = branch_bounds(child_branch(b, i));
      r.add(child_place(b, i), c.lo, c.hi);
    }
  }
  std::lock_guard lock(m);
  memo[key] = r;
  return r;
}

Node branch_node(const Branch& b) {
  Bounds bb = branch_bounds(b);
  Node n;
  n.kind = NodeKind::Deferred;
  n.expander = kExpanderTree;
  n.material = b.bark;
  n.half = (bb.hi - bb.lo) / 2;
  n.params = {static_cast<double>(b.depth), static_cast<double>(b.variant),
              static_cast<double>(b.bark), static_cast<double>(b.leaf),
              static_cast<double>(b.seed)};
  return n;
}

// The map from a branch's frame to its node's centred frame.
Affine branch_to_node(const Branch& b) {
  Bounds bb = branch_bounds(b);
  return Affine::translate(-(bb.lo + bb.hi) / 2);
}

// A square trunk segment: four rectangles around the axis, z from 0 to 1.
Node trunk(uint32_t bark, Affine* to_trunk) {
  Node side;
  side.kind = NodeKind::Terminal;
  side.half = {kRadius, 0.5, 0};
  side.material = bark;
  side.summary.normal = side.normal = {0, 0, 1};
  Node t;
  t.half = {kRadius, kRadius, 0.5};
  t.material = bark;
  for (int k = 0; k < 4; ++k) {
    Affine rz = Affine::rotate({0, 0, 1}, 90.0 * k);
    // The rectangle's frame: x across the face, y up the axis, z out of the face.
    Affine face = compose(rz, Affine::from_basis({0, 1, 0}, {0, 0, 1}, {1, 0, 0}, {kRadius, 0, 0}));
    add_inline_child(t, side, *face.inverse());
  }
  *to_trunk = Affine::translate({0, 0, -0.5});
  return t;
}

class TreeExpander final : public Expander {
 public:
  Node expand(const Node& d) const override {
    Branch b = branch_of(d);
    if (b.depth < 0 || b.depth > 10) throw std::runtime_error("a tree's depth must be 0..10");
    Affine node_to_branch = *branch_to_node(b).inverse();
    Node out;
    out.kind = NodeKind::Interior;
    out.half = d.half;
    out.summary = d.summary;
    out.material = d.material;
    Affine to_trunk;
    Node t = trunk(b.bark, &to_trunk);
    add_inline_child(out, std::move(t), compose(to_trunk, node_to_branch));
    if (b.depth == 0) {
      for (int k = 0; k < 4; ++k) {
        Affine leaf_to_node;
        double area;
        Node leaf = polygon_node(kLeaf, b.leaf, &leaf_to_node, &area);
        leaf.summary.normal = leaf.normal;
        add_inline_child(out, std::move(leaf),
                         compose(leaf_to_node, compose(*leaf_place(k).inverse(), node_to_branch)));
      }
      return out;
    }
    for (int i = 0; i < kBranches; ++i) {
      Branch c = child_branch(b, i);
      Node child = branch_node(c);
      child.summary = d.summary;
      Affine to_child =
          compose(branch_to_node(c), compose(*child_place(b, i).inverse(), node_to_branch));
      add_inline_child(out, std::move(child), to_child);
    }
    return out;
  }
};

}  // namespace

Part add_tree(GraphBuilder& builder, const TreeParams& p) {
  if (p.depth < 0 || p.depth > 10) throw std::invalid_argument("a tree's depth must be 0..10");
  Branch b{p.seed, p.depth, 0, p.bark, p.leaf};
  Node n = branch_node(b);
  n.summary.normal = {0, 0, 1};
  // Every level keeps the total surface near that of the trunk segment.
  return builder.deferred(std::move(n), branch_to_node(b), 4 * kRadius * (p.depth + 1));
}

void register_tree_expander() {
  register_expander(kExpanderTree, std::make_shared<TreeExpander>());
}

}  // namespace boxwood

#include "scenes/auto_hierarchy.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <unordered_map>

#include "scenes/principal_axes.h"

namespace boxwood {

namespace {

struct Bounds {
  Vec3 lo{kInfinity, kInfinity, kInfinity}, hi{-kInfinity, -kInfinity, -kInfinity};
  void add(Vec3 p) {
    lo = vmin(lo, p);
    hi = vmax(hi, p);
  }
  void add(const Bounds& b) {
    lo = vmin(lo, b.lo);
    hi = vmax(hi, b.hi);
  }
  Vec3 centre() const { return (lo + hi) * 0.5; }
  double area() const {
    if (lo.x > hi.x) return 0;
    Vec3 e = hi - lo;
    return 2 * (e.x * e.y + e.y * e.z + e.z * e.x);
  }
};

double half_area(Vec3 h) {
  return 8 * (h.x * h.y + h.y * h.z + h.z * h.x);
}

// Past this depth splits are by count, so a pathological mesh (say, sizes
// growing geometrically) still gives a hierarchy of logarithmic depth.
constexpr int kSahDepth = 24;

class Builder {
 public:
  Builder(GraphBuilder& b, HierarchyItems& items, const HierarchyOptions& o, double pad)
      : builder_(b), items_(items), o_(o), pad_(pad) {}

  Placed build(std::vector<uint32_t> ids, int depth);

 private:
  // A cluster: items [begin, end) of the node's local arrays.
  struct Cluster {
    size_t begin, end;
    Bounds bounds;
    size_t size() const { return end - begin; }
  };
  bool split(Cluster& c, std::vector<uint32_t>& order, Cluster* right, bool by_count) const;

  GraphBuilder& builder_;
  HierarchyItems& items_;
  const HierarchyOptions& o_;
  double pad_;  // every box grows by this: the rounding of building it
  std::vector<Vec3> scratch_;
  // Per node being split: the items' bounds and centres in its frame.
  std::vector<Bounds> box_;
  std::vector<Vec3> centre_;
};

bool Builder::split(Cluster& c, std::vector<uint32_t>& order, Cluster* right, bool by_count) const {
  if (c.size() < 2) return false;
  auto first = order.begin() + static_cast<std::ptrdiff_t>(c.begin);
  auto last = order.begin() + static_cast<std::ptrdiff_t>(c.end);
  Bounds cb;
  for (auto it = first; it != last; ++it) cb.add(centre_[*it]);
  int best_axis = -1;
  double best_cost = kInfinity;
  int best_bin = 0;
  const int nb = o_.bins;
  for (int axis = 0; axis < 3 && !by_count; ++axis) {
    double lo = cb.lo[axis], hi = cb.hi[axis];
    if (!(hi > lo)) continue;
    double scale = nb / (hi - lo);
    std::vector<Bounds> bin(static_cast<size_t>(nb));
    std::vector<size_t> count(static_cast<size_t>(nb), 0);
    for (auto it = first; it != last; ++it) {
      int b = std::min(nb - 1, static_cast<int>((centre_[*it][axis] - lo) * scale));
      bin[static_cast<size_t>(b)].add(box_[*it]);
      count[static_cast<size_t>(b)]++;
    }
    // Sweep: cost of splitting after bin k is area(L)·|L| + area(R)·|R|.
    std::vector<double> left_cost(static_cast<size_t>(nb), 0);
    Bounds acc;
    size_t n = 0;
    for (int k = 0; k < nb - 1; ++k) {
      acc.add(bin[static_cast<size_t>(k)]);
      n += count[static_cast<size_t>(k)];
      left_cost[static_cast<size_t>(k)] = acc.area() * static_cast<double>(n);
    }
    acc = Bounds{};
    n = 0;
    for (int k = nb - 1; k > 0; --k) {
      acc.add(bin[static_cast<size_t>(k)]);
      n += count[static_cast<size_t>(k)];
      double cost = left_cost[static_cast<size_t>(k - 1)] + acc.area() * static_cast<double>(n);
      if (n < c.size() && n > 0 && cost < best_cost) {
        best_cost = cost;
        best_axis = axis;
        best_bin = k;
      }
    }
  }
  std::vector<uint32_t>::iterator mid;
  if (best_axis >= 0) {
    int a = best_axis;
    double lo = cb.lo[a], scale = nb / (cb.hi[a] - cb.lo[a]);
    mid = std::partition(first, last, [&](uint32_t i) {
      return std::min(nb - 1, static_cast<int>((centre_[i][a] - lo) * scale)) < best_bin;
    });
  } else {
    // All centres coincide, or past the SAH depth: halve along the widest axis.
    Vec3 e = cb.hi - cb.lo;
    int a = e.x >= e.y && e.x >= e.z ? 0 : (e.y >= e.z ? 1 : 2);
    mid = first + static_cast<std::ptrdiff_t>(c.size() / 2);
    std::nth_element(first, mid, last, [&](uint32_t i, uint32_t j) {
      return centre_[i][a] < centre_[j][a] || (centre_[i][a] == centre_[j][a] && i < j);
    });
  }
  if (mid == first || mid == last) return false;
  size_t m = static_cast<size_t>(mid - order.begin());
  *right = {m, c.end, {}};
  c.end = m;
  c.bounds = Bounds{};
  for (size_t i = c.begin; i < c.end; ++i) c.bounds.add(box_[order[i]]);
  for (size_t i = right->begin; i < right->end; ++i) right->bounds.add(box_[order[i]]);
  return true;
}

Placed Builder::build(std::vector<uint32_t> ids, int depth) {
  if (ids.size() == 1) return items_.make(ids[0]);
  // The node's frame: principal axes of all its points (or the mesh's axes).
  Moments mo;
  for (uint32_t id : ids) {
    items_.points(id, &scratch_);
    for (Vec3 p : scratch_) mo.add(p);
  }
  Axes ax = o_.oriented ? mo.axes() : Axes{{Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}}, {}};
  Affine to_frame;  // the items' frame → this node's axes
  for (int r = 0; r < 3; ++r)
    to_frame.m[static_cast<size_t>(r)] = {ax.axis[static_cast<size_t>(r)].x,
                                          ax.axis[static_cast<size_t>(r)].y,
                                          ax.axis[static_cast<size_t>(r)].z, 0};

  // The items' bounds in the node's axes; together, the node's own box (the
  // hull of the points below, tighter than the hull of the children's boxes).
  box_.assign(ids.size(), Bounds{});
  centre_.assign(ids.size(), Vec3{});
  Bounds all;
  for (size_t k = 0; k < ids.size(); ++k) {
    items_.points(ids[k], &scratch_);
    for (Vec3 p : scratch_) box_[k].add(to_frame.vector(p));
    centre_[k] = box_[k].centre();
    all.add(box_[k]);
  }
  // Groups of local indices (into ids, box_ and centre_).
  std::vector<std::vector<uint32_t>> groups;
  if (ids.size() <= static_cast<size_t>(o_.leaf)) {
    for (uint32_t k = 0; k < ids.size(); ++k) groups.push_back({k});
  } else {
    std::vector<uint32_t> order(ids.size());
    std::iota(order.begin(), order.end(), 0u);
    std::vector<Cluster> clusters{{0, ids.size(), {}}};
    for (size_t k = 0; k < ids.size(); ++k) clusters[0].bounds.add(box_[k]);
    while (clusters.size() < static_cast<size_t>(o_.branching)) {
      // Split the cluster that costs most: area × items.
      size_t pick = clusters.size();
      double worst = -1;
      for (size_t c = 0; c < clusters.size(); ++c) {
        double cost = clusters[c].bounds.area() * static_cast<double>(clusters[c].size());
        if (clusters[c].size() > 1 && cost > worst) {
          worst = cost;
          pick = c;
        }
      }
      if (pick == clusters.size()) break;
      Cluster right{};
      if (!split(clusters[pick], order, &right, depth >= kSahDepth)) {
        if (!split(clusters[pick], order, &right, true)) break;
      }
      clusters.push_back(right);
    }
    for (const Cluster& c : clusters) {
      std::vector<uint32_t> g;
      for (size_t i = c.begin; i < c.end; ++i) g.push_back(order[i]);
      groups.push_back(std::move(g));
    }
  }
  // Children that are single faces go into one face array; the rest are
  // built below (or made, for single items).
  // (Faces first: building below reuses box_.)
  std::vector<FaceItem> faces;
  Bounds face_box;
  for (const auto& g : groups) {
    if (g.size() == 1 && items_.is_face(ids[g[0]])) {
      faces.push_back(items_.make_face(ids[g[0]]));
      face_box.add(box_[g[0]]);
    }
  }
  std::vector<Placed> children;
  children.reserve(groups.size());
  for (const auto& g : groups) {
    if (g.size() == 1 && items_.is_face(ids[g[0]])) continue;
    std::vector<uint32_t> sub;
    sub.reserve(g.size());
    for (uint32_t k : g) sub.push_back(ids[k]);
    Placed p = build(std::move(sub), depth + 1);
    p.place = compose(to_frame, p.place);
    children.push_back(std::move(p));
  }
  ids.clear();
  ids.shrink_to_fit();
  Vec3 pad{pad_, pad_, pad_};
  std::vector<PlacedFace> placed_faces;
  for (const FaceItem& f : faces) placed_faces.push_back({&f, to_frame});
  Part part;
  if (children.empty()) {
    part = builder_.face_array(placed_faces, all.lo - pad, all.hi + pad);
  } else {
    if (faces.size() == 1) {
      Part p = builder_.add_face(std::move(faces[0]));
      children.push_back({p, to_frame});
    } else if (faces.size() > 1) {
      // The array is built in the node's axes, as the group is.
      Part fa = builder_.face_array(placed_faces, face_box.lo - pad, face_box.hi + pad);
      children.push_back({fa, Affine::identity()});
    }
    part = builder_.group(children, all.lo - pad, all.hi + pad);
  }
  // The node was built in its axes; its definition frame is the items'.
  part.def_to_node = compose(part.def_to_node, to_frame);
  return {part, Affine::identity()};
}

}  // namespace

double rounding_reach(double magnitude) {
  return magnitude * gamma(32);
}

void check_options(const HierarchyOptions& o) {
  if (o.branching < 2 || o.branching > 64)
    throw std::invalid_argument("branching must be from 2 to 64");
  if (o.leaf < 1 || o.leaf > 64) throw std::invalid_argument("leaf must be from 1 to 64");
  if (o.bins < 2 || o.bins > 256) throw std::invalid_argument("bins must be from 2 to 256");
}

void box_corners(const Placed& p, std::vector<Vec3>* out) {
  out->clear();
  auto node_to_def = p.part.def_to_node.inverse();
  if (!node_to_def) throw std::invalid_argument("a part's frame is singular");
  Affine a = compose(p.place, *node_to_def);
  Vec3 h = p.part.half;
  for (int k = 0; k < 8; ++k)
    out->push_back(a.point({k & 1 ? h.x : -h.x, k & 2 ? h.y : -h.y, k & 4 ? h.z : -h.z}));
}

Placed build_hierarchy(GraphBuilder& builder, HierarchyItems& items, const HierarchyOptions& o) {
  check_options(o);
  if (items.size() == 0) throw std::invalid_argument("a hierarchy needs at least one item");
  std::vector<uint32_t> ids(items.size());
  std::iota(ids.begin(), ids.end(), 0u);
  double magnitude = 0;
  std::vector<Vec3> pts;
  for (size_t i = 0; i < items.size(); ++i) {
    items.points(i, &pts);
    for (Vec3 p : pts) magnitude = std::max(magnitude, max_component(abs(p)));
  }
  return Builder(builder, items, o, 2 * rounding_reach(magnitude)).build(std::move(ids), 0);
}

double expected_box_tests(NodeSource& nodes, const Edge& root, double region_area) {
  // S(n) = area(n)·|edges(n)| + Σ S(child)·scale², memoised over the DAG.
  std::unordered_map<NodeId, double> memo;
  auto walk = [&](auto&& self, NodeId id) -> double {
    if (auto it = memo.find(id); it != memo.end()) return it->second;
    NodePtr n = nodes.get(id);
    double s = 0;
    if (n->kind == NodeKind::Interior) {
      s = half_area(n->half) * static_cast<double>(n->children.size());
      for (size_t i = 0; i < n->children.size(); ++i) {
        double scale2 = std::pow(std::fabs(n->children.to_child(i).determinant()), -2.0 / 3.0);
        s += self(self, n->children.id(i)) * scale2;
      }
    } else if (n->kind == NodeKind::Terminal && n->terminal == TerminalKind::FaceArray) {
      s = half_area(n->half) * static_cast<double>(n->faces.size());  // each face a test
    }
    memo[id] = s;
    return s;
  };
  double area = region_area > 0 ? region_area : half_area(root.child_half);
  if (!(area > 0)) return 1;
  return 1 + walk(walk, root.child) / area;
}

}  // namespace boxwood

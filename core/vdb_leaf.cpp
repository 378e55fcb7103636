#include "core/vdb_leaf.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>

namespace boxwood {

namespace {

// Parameters of a leaf: accuracy, the position of sample (0,0,0) in the node's
// frame, then the samples. Of a cell: accuracy, the position of its corner
// (0,0,0) in its frame, then its 8 corners, index dx·4 + dy·2 + dz.
constexpr size_t kLeafHeader = 4;
constexpr size_t kLeafParams = kLeafHeader + kPackedSamples;
constexpr size_t kCellHeader = 4;
constexpr size_t kCellParams = kCellHeader + 8;

using Corners = std::array<double, 8>;

int sample_index(int x, int y, int z) {
  return (x * kVdbSamples + y) * kVdbSamples + z;
}

template <class Values>
Corners corners_of(const Values& v, size_t base, int x, int y, int z) {
  Corners c;
  for (int k = 0; k < 8; ++k)
    c[k] =
        static_cast<double>(v[base + sample_index(x + (k >> 2), y + ((k >> 1) & 1), z + (k & 1))]);
  return c;
}

bool holds_surface(const Corners& c) {
  auto [lo, hi] = std::minmax_element(c.begin(), c.end());
  return *lo <= 0 && *hi >= 0;
}

// The trilinear field at u ∈ [0,1]³ (cell coordinates) and its gradient.
double field(const Corners& c, Vec3 u) {
  double x0 = c[0] + (c[4] - c[0]) * u.x, x1 = c[1] + (c[5] - c[1]) * u.x;
  double x2 = c[2] + (c[6] - c[2]) * u.x, x3 = c[3] + (c[7] - c[3]) * u.x;
  double y0 = x0 + (x2 - x0) * u.y, y1 = x1 + (x3 - x1) * u.y;
  return y0 + (y1 - y0) * u.z;
}

Vec3 gradient(const Corners& c, Vec3 u) {
  auto bilerp = [](double a, double b, double cc, double d, double s, double t) {
    return (a * (1 - t) + b * t) * (1 - s) + (cc * (1 - t) + d * t) * s;
  };
  // Differences along each axis, interpolated over the other two.
  double gx = bilerp(c[4] - c[0], c[5] - c[1], c[6] - c[2], c[7] - c[3], u.y, u.z);
  double gy = bilerp(c[2] - c[0], c[3] - c[1], c[6] - c[4], c[7] - c[5], u.x, u.z);
  double gz = bilerp(c[1] - c[0], c[3] - c[2], c[5] - c[4], c[7] - c[6], u.x, u.y);
  return {gx, gy, gz};
}

Vec3 unit_or_up(Vec3 g) {
  return length(g) > 0 ? normalize(g) : Vec3{0, 0, 1};
}

Corners cell_corners(const Node& n) {
  Corners c;
  for (int k = 0; k < 8; ++k) c[k] = n.params[kCellHeader + k];
  return c;
}

// A point of a cell's frame in cell coordinates [0,1]³.
Vec3 to_cell(const Node& n, Vec3 p) {
  Vec3 u = p - Vec3{n.params[1], n.params[2], n.params[3]};
  return {std::clamp(u.x, 0.0, 1.0), std::clamp(u.y, 0.0, 1.0), std::clamp(u.z, 0.0, 1.0)};
}

// Where, along axis `a` of the cell, the zero set of the trilinear field
// lies: a slice x_a = s holds a zero iff the four edges along `a`, linear in
// s, are not all of one sign (a bilinear slice has its extremes at its
// corners). The hull of those s, as [lo, hi] ⊂ [0, 1].
void zero_range(const Corners& c, int a, double* lo, double* hi) {
  int stride = 4 >> a;                                    // corner index bit of axis a
  double pos_lo = 0, pos_hi = 1, neg_lo = 0, neg_hi = 1;  // all > 0, all < 0
  for (int k = 0; k < 8; ++k) {
    if (k & stride) continue;
    double v0 = c[k], v1 = c[k + stride];
    // {s : v0 + (v1 - v0) s > 0} and {... < 0}, each a half-line or all/none.
    auto keep = [&](double w0, double w1, double* l, double* h) {
      if (w0 <= 0 && w1 <= 0) {
        *l = 1, *h = 0;  // empty
      } else if (w0 < 0 || w1 < 0) {
        double r = w0 / (w0 - w1);
        if (w1 > w0)
          *l = std::max(*l, r);
        else
          *h = std::min(*h, r);
      }
    };
    keep(v0, v1, &pos_lo, &pos_hi);
    keep(-v0, -v1, &neg_lo, &neg_hi);
  }
  *lo = 0, *hi = 1;
  for (int i = 0; i < 2; ++i) {  // skip the one-signed stretches at either end
    if (pos_lo <= *lo && *lo < pos_hi) *lo = pos_hi;
    if (neg_lo <= *lo && *lo < neg_hi) *lo = neg_hi;
    if (pos_lo < *hi && *hi <= pos_hi) *hi = pos_lo;
    if (neg_lo < *hi && *hi <= neg_hi) *hi = neg_lo;
  }
  if (!(*lo <= *hi)) *lo = 0, *hi = 1;  // degenerate (all zero): the whole cell
  constexpr double kMargin = 1e-7;      // the roots' rounding
  *lo = std::max(0.0, *lo - kMargin);
  *hi = std::min(1.0, *hi + kMargin);
}

// An interior node over `kids` (inline), each placed at its centre in the
// node's frame; the node's box is their hull, returned centred: `centre` gets
// where its centre was.
Node inline_group(std::vector<Node> kids, const std::vector<Vec3>& centres, const Summary& base,
                  uint32_t material, Vec3* centre) {
  Vec3 lo{kInfinity, kInfinity, kInfinity}, hi = -lo;
  Vec3 normal_sum{0, 0, 0};
  for (size_t i = 0; i < kids.size(); ++i) {
    lo = vmin(lo, centres[i] - kids[i].half);
    hi = vmax(hi, centres[i] + kids[i].half);
    normal_sum += kids[i].summary.normal;
  }
  *centre = (lo + hi) / 2;
  Node g;
  g.kind = NodeKind::Interior;
  g.half = (hi - lo) / 2;
  g.material = material;
  g.summary = base;
  g.summary.normal = unit_or_up(normal_sum);
  g.edges.reserve(kids.size());
  for (size_t i = 0; i < kids.size(); ++i) {
    Edge e;
    e.to_child = Affine::translate(-(centres[i] - *centre));
    e.child_half = kids[i].half;
    e.child_summary = kids[i].summary;
    g.edges.push_back(e);
  }
  g.inline_children = std::move(kids);
  return g;
}

class VdbLeafExpander final : public Expander {
 public:
  Node expand(const Node& d) const override {
    if (d.params.size() != kLeafParams)
      throw std::runtime_error("a VDB leaf needs " + std::to_string(kLeafParams) + " parameters");
    double accuracy = d.params[0];
    Vec3 origin{d.params[1], d.params[2], d.params[3]};
    std::array<float, kVdbLeafValues> values;
    for (size_t k = 0; k < values.size(); ++k) values[k] = packed_sample(d.params, kLeafHeader, k);
    // Cells grouped by octant (4³ cells each), so a ray tests 8 boxes and then
    // the cells of the octants it pierces rather than all 512. Counted first:
    // an expansion is made on a ray's first touch, and its vectors sized
    // exactly are what it costs in memory (and in page faults) to keep.
    auto octant = [](int x, int y, int z) { return (x / 4) * 4 + (y / 4) * 2 + z / 4; };
    std::array<uint16_t, kVdbLeafDim * kVdbLeafDim * kVdbLeafDim> surface;
    std::array<size_t, 8> count{};
    size_t n_surface = 0;
    for (int x = 0; x < kVdbLeafDim; ++x)
      for (int y = 0; y < kVdbLeafDim; ++y)
        for (int z = 0; z < kVdbLeafDim; ++z)
          if (holds_surface(corners_of(values, 0, x, y, z))) {
            surface[n_surface++] = static_cast<uint16_t>((x * kVdbLeafDim + y) * kVdbLeafDim + z);
            ++count[octant(x, y, z)];
          }
    std::array<std::vector<Node>, 8> cells;
    std::array<std::vector<Vec3>, 8> centres;
    for (int k = 0; k < 8; ++k) cells[k].reserve(count[k]), centres[k].reserve(count[k]);
    for (size_t i = 0; i < n_surface; ++i) {
      int x = surface[i] / (kVdbLeafDim * kVdbLeafDim), y = surface[i] / kVdbLeafDim % kVdbLeafDim,
          z = surface[i] % kVdbLeafDim;
      Corners c = corners_of(values, 0, x, y, z);
      // The cell's box is the hull of its piece of the zero set.
      Vec3 lo, hi;
      for (int a = 0; a < 3; ++a) zero_range(c, a, &lo[a], &hi[a]);
      Vec3 mid = (lo + hi) / 2;
      Node cell;
      cell.kind = NodeKind::Terminal;
      cell.half = (hi - lo) / 2;
      cell.material = d.material;
      cell.normal = unit_or_up(gradient(c, {0.5, 0.5, 0.5}));
      cell.summary = d.summary;
      cell.summary.normal = cell.normal;
      cell.params.reserve(kCellParams);
      cell.params = {accuracy, -mid.x, -mid.y, -mid.z};
      cell.params.insert(cell.params.end(), c.begin(), c.end());
      int oct = octant(x, y, z);
      cells[oct].push_back(std::move(cell));
      centres[oct].push_back(origin + Vec3{x + mid.x, y + mid.y, z + mid.z});
    }
    std::vector<Node> octants;
    std::vector<Vec3> octant_centres;
    size_t n_octants = static_cast<size_t>(
        std::count_if(count.begin(), count.end(), [](size_t c) { return c > 0; }));
    octants.reserve(n_octants);
    octant_centres.reserve(n_octants);
    for (int k = 0; k < 8; ++k) {
      if (cells[k].empty()) continue;
      Vec3 centre;
      octants.push_back(
          inline_group(std::move(cells[k]), centres[k], d.summary, d.material, &centre));
      octant_centres.push_back(centre);
    }
    if (octants.empty()) throw std::runtime_error("a VDB leaf holds no surface");
    Vec3 centre;
    Node out = inline_group(std::move(octants), octant_centres, d.summary, d.material, &centre);
    // The leaf's frame is centred on the same cells, so `centre` is the origin;
    // the deferred box is the one the parent tested.
    out.half = d.half;
    for (size_t i = 0; i < out.edges.size(); ++i)
      out.edges[i].to_child = Affine::translate(-octant_centres[i]);
    return out;
  }
};

}  // namespace

std::optional<Part> add_vdb_leaf(GraphBuilder& builder, const VdbLeafSamples& leaf,
                                 VdbAccuracy accuracy, uint32_t material) {
  Vec3 lo{kInfinity, kInfinity, kInfinity}, hi = -lo;
  Vec3 normal_sum{0, 0, 0};
  int count = 0;
  for (int x = 0; x < kVdbLeafDim; ++x)
    for (int y = 0; y < kVdbLeafDim; ++y)
      for (int z = 0; z < kVdbLeafDim; ++z) {
        Corners c = corners_of(leaf.values, 0, x, y, z);
        if (!holds_surface(c)) continue;
        Vec3 cell{static_cast<double>(x), static_cast<double>(y), static_cast<double>(z)};
        lo = vmin(lo, cell);
        hi = vmax(hi, cell + Vec3{1, 1, 1});
        normal_sum += unit_or_up(gradient(c, {0.5, 0.5, 0.5}));
        ++count;
      }
  if (count == 0) return std::nullopt;
  Vec3 o{static_cast<double>(leaf.origin[0]), static_cast<double>(leaf.origin[1]),
         static_cast<double>(leaf.origin[2])};
  Vec3 centre = (lo + hi) / 2;  // relative to the leaf's origin
  Node n;
  n.kind = NodeKind::Deferred;
  n.expander = kExpanderVdb;
  n.material = material;
  n.half = (hi - lo) / 2;
  n.summary.normal = unit_or_up(normal_sum);
  n.params.reserve(kLeafParams);
  n.params = {static_cast<double>(accuracy), -centre.x, -centre.y, -centre.z};
  pack_samples(leaf.values, &n.params);
  return builder.deferred(std::move(n), Affine::translate(-(o + centre)), count);
}

void pack_samples(const std::array<float, kVdbLeafValues>& v, std::vector<double>* out) {
  for (size_t k = 0; k < v.size(); k += 2) {
    uint32_t lo = std::bit_cast<uint32_t>(v[k]);
    uint32_t hi = k + 1 < v.size() ? std::bit_cast<uint32_t>(v[k + 1]) : 0;
    out->push_back(std::bit_cast<double>(uint64_t{hi} << 32 | lo));
  }
}

float packed_sample(const std::vector<double>& p, size_t base, size_t k) {
  uint64_t bits = std::bit_cast<uint64_t>(p[base + k / 2]);
  return std::bit_cast<float>(static_cast<uint32_t>(k % 2 ? bits >> 32 : bits));
}

bool is_voxel_cell(const Node& n) {
  return n.kind == NodeKind::Terminal && n.params.size() == kCellParams;
}

bool is_refined_cell(const Node& n) {
  return is_voxel_cell(n) && n.params[0] == static_cast<double>(VdbAccuracy::Refined);
}

bool intersect_voxel_cell(const Node& n, const Ray& r, double tmin, double tmax, double* t) {
  Interval iv;
  if (!slab_test(n.half, r, -kInfinity, kInfinity, &iv)) return false;
  Corners c = cell_corners(n);
  auto f = [&](double s) { return field(c, to_cell(n, r.at(s))); };
  auto crosses = [](double fa, double fb) { return (fa < 0) != (fb < 0) || fa == 0 || fb == 0; };
  if (!is_refined_cell(n)) {
    // The plain box: the middle of the ray's chord through the box, within
    // half the chord of the surface. A ray may pierce the box of a curved
    // piece of surface without crossing it, so the chord must change sign at
    // its ends or middle: three field values, no root finding. A ray that
    // starts inside leaves without a hit, as from any point-box.
    double mid = (iv.t0 + iv.t1) / 2;
    if (iv.t0 < tmin || mid > tmax) return false;
    double f0 = f(iv.t0), fm = f(mid), f1 = f(iv.t1);
    if (!crosses(f0, fm) && !crosses(fm, f1)) return false;
    *t = mid;
    return true;
  }
  double ta = std::max(iv.t0, tmin), tb = std::min(iv.t1, tmax);
  if (!(ta <= tb)) return false;
  // March in steps to the first sign change, then bisect it.
  constexpr int kSteps = 8, kBisections = 40;
  double a = ta, fa = f(ta);
  if (fa == 0) return *t = ta, true;
  for (int k = 1; k <= kSteps; ++k) {
    double b = ta + (tb - ta) * k / kSteps, fb = f(b);
    if ((fa < 0) == (fb < 0) && fb != 0) {
      a = b, fa = fb;
      continue;
    }
    for (int i = 0; i < kBisections && a < b; ++i) {
      double m = (a + b) / 2, fm = f(m);
      if ((fa < 0) == (fm < 0) && fm != 0)
        a = m, fa = fm;
      else
        b = m;
    }
    *t = b;
    return true;
  }
  return false;
}

Vec3 voxel_cell_normal(const Node& n, Vec3 p) {
  Vec3 g = gradient(cell_corners(n), to_cell(n, p));
  return length(g) > 0 ? normalize(g) : n.normal;
}

void register_vdb_expander() {
  register_expander(kExpanderVdb, std::make_shared<VdbLeafExpander>());
}

}  // namespace boxwood

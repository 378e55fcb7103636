#include "core/vdb_leaf.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>

#include "core/trace.h"

namespace boxwood {

namespace {

// Parameters of a leaf: accuracy, the position of sample (0,0,0) in the node's
// frame, then the samples. Of its expansion (a cell array): a header, eight
// octant records, then one record per surface cell, grouped by octant.
constexpr size_t kLeafHeader = 4;
constexpr size_t kLeafParams = kLeafHeader + kPackedSamples;
// Cell array header: accuracy, cell count, position of sample (0,0,0).
constexpr size_t kArrayHeader = 5;
// Octant record: first cell, cell count, the hull of its cells' boxes (lo, hi).
constexpr size_t kOctantRecord = 8;
constexpr size_t kCellsStart = kArrayHeader + 8 * kOctantRecord;
// Cell record: its index x·64 + y·8 + z, its box (lo, hi), its 8 corner
// values (index dx·4 + dy·2 + dz). Boxes are in the leaf's frame.
constexpr size_t kCellRecord = 1 + 6 + 8;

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

// One cell of a cell array, read in place.
struct CellView {
  Vec3 lo, hi;      // its box, in the leaf's frame
  Vec3 corner0;     // where its sample (0,0,0) is, in the leaf's frame
  Corners corners;  // the field at its 8 samples

  CellView(const Node& n, uint32_t cell) {
    const double* p = n.params.data();
    const double* c = p + kCellsStart + cell * kCellRecord;
    int xyz = static_cast<int>(c[0]);
    corner0 = Vec3{p[2], p[3], p[4]} + Vec3{static_cast<double>(xyz / 64),
                                            static_cast<double>(xyz / 8 % 8),
                                            static_cast<double>(xyz % 8)};
    lo = {c[1], c[2], c[3]};
    hi = {c[4], c[5], c[6]};
    for (int k = 0; k < 8; ++k) corners[k] = c[7 + k];
  }
  // A point of the leaf's frame in cell coordinates [0,1]³.
  Vec3 to_cell(Vec3 p) const {
    Vec3 u = p - corner0;
    return {std::clamp(u.x, 0.0, 1.0), std::clamp(u.y, 0.0, 1.0), std::clamp(u.z, 0.0, 1.0)};
  }
};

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

class VdbLeafExpander final : public Expander {
 public:
  Node expand(const Node& d) const override {
    if (d.params.size() != kLeafParams)
      throw std::runtime_error("a VDB leaf needs " + std::to_string(kLeafParams) + " parameters");
    double accuracy = d.params[0];
    Vec3 origin{d.params[1], d.params[2], d.params[3]};
    std::array<float, kVdbLeafValues> values;
    for (size_t k = 0; k < values.size(); ++k) values[k] = packed_sample(d.params, kLeafHeader, k);
    // The expansion is one terminal holding the leaf's surface cells as
    // records in one array, rather than a node per cell: it is made on a
    // ray's first touch, and what it costs to make and keep is its bytes (a
    // node and an edge per cell were five times as many, docs/BENCHMARKS.md).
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
    if (n_surface == 0) throw std::runtime_error("a VDB leaf holds no surface");
    // Cells grouped by octant: a ray tests the octants' hulls, then the cells
    // of those it pierces.
    std::array<size_t, 8> first{};
    for (int k = 1; k < 8; ++k) first[k] = first[k - 1] + count[k - 1];
    Node out;
    out.kind = NodeKind::Terminal;
    out.terminal = TerminalKind::VoxelCells;
    out.half = d.half;  // the deferred box is the one the parent tested
    out.material = d.material;
    out.normal = d.summary.normal;
    out.summary = d.summary;
    out.params.assign(kCellsStart + n_surface * kCellRecord, 0.0);
    double* p = out.params.data();
    p[0] = accuracy;
    p[1] = static_cast<double>(n_surface);
    p[2] = origin.x, p[3] = origin.y, p[4] = origin.z;
    std::array<size_t, 8> next = first;
    std::array<Vec3, 8> lo_oct, hi_oct;
    lo_oct.fill({kInfinity, kInfinity, kInfinity});
    hi_oct.fill(-lo_oct[0]);
    for (size_t i = 0; i < n_surface; ++i) {
      int x = surface[i] / (kVdbLeafDim * kVdbLeafDim), y = surface[i] / kVdbLeafDim % kVdbLeafDim,
          z = surface[i] % kVdbLeafDim;
      Corners c = corners_of(values, 0, x, y, z);
      // The cell's box is the hull of its piece of the zero set.
      Vec3 lo, hi;
      for (int a = 0; a < 3; ++a) zero_range(c, a, &lo[a], &hi[a]);
      Vec3 at =
          origin + Vec3{static_cast<double>(x), static_cast<double>(y), static_cast<double>(z)};
      lo += at, hi += at;
      int oct = octant(x, y, z);
      lo_oct[oct] = vmin(lo_oct[oct], lo);
      hi_oct[oct] = vmax(hi_oct[oct], hi);
      double* rec = p + kCellsStart + next[oct]++ * kCellRecord;
      rec[0] = (x * 8 + y) * 8 + z;
      for (int a = 0; a < 3; ++a) rec[1 + a] = lo[a], rec[4 + a] = hi[a];
      for (int k = 0; k < 8; ++k) rec[7 + k] = c[k];
    }
    for (int k = 0; k < 8; ++k) {
      double* rec = p + kArrayHeader + k * kOctantRecord;
      rec[0] = static_cast<double>(first[k]);
      rec[1] = static_cast<double>(count[k]);
      for (int a = 0; a < 3; ++a) rec[2 + a] = lo_oct[k][a], rec[5 + a] = hi_oct[k][a];
    }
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

std::string check_voxel_cells(const Node& n) {
  if (n.params.size() < kCellsStart) return "a voxel cell array without its header";
  double cells = n.params[1];
  if (!(cells >= 1 && cells <= kVdbLeafDim * kVdbLeafDim * kVdbLeafDim) ||
      n.params.size() != kCellsStart + static_cast<size_t>(cells) * kCellRecord)
    return "a voxel cell array whose size does not match its cell count";
  return "";
}

namespace {

// The hit of one cell in [tmin, tmax], given the ray's chord `iv` through its box.
bool intersect_cell(const CellView& cell, bool refined, const Ray& r, Interval iv, double tmin,
                    double tmax, double* t) {
  auto f = [&](double s) { return field(cell.corners, cell.to_cell(r.at(s))); };
  auto crosses = [](double fa, double fb) { return (fa < 0) != (fb < 0) || fa == 0 || fb == 0; };
  if (!refined) {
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

}  // namespace

bool intersect_voxel_leaf(const Node& n, const Ray& r, double tmin, double tmax, uint64_t path,
                          uint64_t exclude, double* t, uint32_t* cell) {
  const double* p = n.params.data();
  bool refined = p[0] == static_cast<double>(VdbAccuracy::Refined);
  // The cells whose boxes the ray pierces (in the octants it pierces), by
  // where it enters them; then the hits in that order, until the next cell
  // starts beyond the best (a cell's hit is never before its entry).
  struct Entry {  // no default member values: the array is not filled on every call
    double t0, t1;
    uint32_t cell;
  };
  std::array<Entry, kVdbLeafDim * kVdbLeafDim * kVdbLeafDim> pierced;
  size_t count = 0;
  SlabRay ar(r);
  for (int k = 0; k < 8; ++k) {
    const double* oct = p + kArrayHeader + k * kOctantRecord;
    auto begin = static_cast<uint32_t>(oct[0]), end = begin + static_cast<uint32_t>(oct[1]);
    Interval iv;
    if (begin == end ||
        !slab_test({oct[2], oct[3], oct[4]}, {oct[5], oct[6], oct[7]}, ar, tmin, tmax, &iv))
      continue;
    for (uint32_t i = begin; i < end; ++i) {
      const double* c = p + kCellsStart + i * kCellRecord;
      // The whole chord: a box hit is its middle, and one that starts
      // before tmin is no hit.
      if (slab_test({c[1], c[2], c[3]}, {c[4], c[5], c[6]}, ar, -kInfinity, kInfinity, &iv) &&
          iv.t1 >= tmin && iv.t0 <= tmax)
        pierced[count++] = {iv.t0, iv.t1, i};
    }
  }
  std::sort(pierced.begin(), pierced.begin() + static_cast<std::ptrdiff_t>(count),
            [](const Entry& a, const Entry& b) {
              return a.t0 < b.t0 || (a.t0 == b.t0 && a.cell < b.cell);
            });
  bool found = false;
  double best = tmax;
  for (size_t j = 0; j < count && !(found && pierced[j].t0 > best); ++j) {
    uint32_t i = pierced[j].cell;
    double tc;
    Interval chord{pierced[j].t0, pierced[j].t1};
    if (intersect_cell(CellView(n, i), refined, r, chord, tmin, best, &tc) &&
        (!found || tc < best) && (exclude == 0 || extend_path(path, i) != exclude))
      best = tc, *cell = i, found = true;
  }
  if (found) *t = best;
  return found;
}

Vec3 voxel_leaf_normal(const Node& n, uint32_t cell, Vec3 p) {
  CellView c(n, cell);
  bool refined = n.params[0] == static_cast<double>(VdbAccuracy::Refined);
  Vec3 g = gradient(c.corners, refined ? c.to_cell(p) : Vec3{0.5, 0.5, 0.5});
  return length(g) > 0 ? normalize(g) : n.normal;
}

double voxel_cell_diagonal(const Node& n, uint32_t cell) {
  CellView c(n, cell);
  return length(c.hi - c.lo);
}

void register_vdb_expander() {
  register_expander(kExpanderVdb, std::make_shared<VdbLeafExpander>());
}

}  // namespace boxwood

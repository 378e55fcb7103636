#include "core/vdb_fog.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "base/prefault.h"
#include "core/box.h"

namespace boxwood {

namespace {

using namespace vdb_block;

// Header: kind, the offset from the frame to block coordinates (voxels from
// the block's origin), leaf count, tile value count, a uniform block's density.
constexpr size_t kKind = 0, kOffset = 1, kLeafCount = 4, kTileCount = 5, kDensity = 6;
constexpr double kTableBlock = 0, kUniformBlock = 1;
// Bytes: the slot table (0: empty; 1 + a leaf's record; kTileBit + a tile
// value's index), the tile values (floats, padded to 8 bytes), then the leaf
// records: the 9³ samples, the hull of the cells with density (lo, hi in the
// leaf's cells), the slot, and the leaf's step scale.
constexpr uint16_t kTileBit = 0x8000;
constexpr size_t kTableBytes = kVdbSlotCount * 2;
constexpr size_t kSamplesAt = 0, kHullAt = kVdbLeafValues * 4, kSlotAt = kHullAt + 6,
                 kScaleAt = kSlotAt + 2;
constexpr size_t kRecordBytes = (kScaleAt + 4 + 7) / 8 * 8;
// Constant stretches and smooth leaves are marched this many times coarser.
constexpr double kCoarsest = 8;

size_t tile_bytes(size_t tiles) {
  return (tiles * 4 + 7) / 8 * 8;
}

const unsigned char* record(const Node& n, size_t leaf) {
  return bytes(n) + kTableBytes + tile_bytes(static_cast<size_t>(n.params[kTileCount])) +
         leaf * kRecordBytes;
}

// Trilinear density at u ∈ [0, 8]³ of a leaf's samples.
double density(const unsigned char* samples, Vec3 u) {
  int i[3];
  double f[3];
  for (int a = 0; a < 3; ++a) {
    double v = std::clamp(u[a], 0.0, static_cast<double>(kVdbLeafDim));
    i[a] = std::min(static_cast<int>(v), kVdbLeafDim - 1);
    f[a] = v - i[a];
  }
  double r = 0;
  for (int k = 0; k < 8; ++k) {
    int dx = k >> 2, dy = (k >> 1) & 1, dz = k & 1;
    double w = (dx ? f[0] : 1 - f[0]) * (dy ? f[1] : 1 - f[1]) * (dz ? f[2] : 1 - f[2]);
    if (w > 0) r += w * load<float>(samples + 4 * sample_index(i[0] + dx, i[1] + dy, i[2] + dz));
  }
  return r;
}

// Emits (t, density · length) steps along the ray in order; emit returns
// false to stop. `whole`: constant stretches as one step (exact for a depth).
template <class Emit>
void walk_fog(const Node& n, const Ray& r, double tmin, double tmax, double step_voxels, bool whole,
              Emit&& emit) {
  Interval box;
  if (!slab_test(n.half, r, tmin, tmax, &box)) return;
  double voxels_per_t = length(r.d);  // the frame is index space: one unit a voxel
  double step_t = step_voxels / voxels_per_t;
  // A stretch of constant density: exact whatever its length, so it is cut
  // only for the in-scattering (which varies along it).
  auto constant = [&](double t0, double t1, double rho) {
    double len = t1 - t0;
    if (!(len > 0) || !(rho > 0)) return true;
    if (whole) return emit((t0 + t1) / 2, rho * len);
    double k = std::ceil(len / (kCoarsest * step_t));
    int steps = static_cast<int>(std::min(k, 1e6));
    double dt = len / steps;
    for (int i = 0; i < steps; ++i)
      if (!emit(t0 + (i + 0.5) * dt, rho * dt)) return false;
    return true;
  };
  if (n.params[kKind] == kUniformBlock) {
    constant(box.t0, box.t1, n.params[kDensity]);
    return;
  }
  const double* p = n.params.data();
  Vec3 qv = r.o + Vec3{p[kOffset], p[kOffset + 1], p[kOffset + 2]};
  const double q[3] = {qv.x, qv.y, qv.z}, d[3] = {r.d.x, r.d.y, r.d.z};
  double qs[3], ds[3], invs[3];
  for (int a = 0; a < 3; ++a)
    qs[a] = q[a] / kVdbLeafDim, ds[a] = d[a] / kVdbLeafDim,
    invs[a] = d[a] != 0 ? kVdbLeafDim / d[a] : INFINITY;
  const SlabRay slab(Ray{qv, r.d});
  const unsigned char* table = bytes(n);
  const unsigned char* tiles = table + kTableBytes;
  // Consecutive slots of one tile value are one stretch.
  double run0 = 0, run1 = 0, run_rho = 0;
  bool going = true;
  auto flush = [&] {
    if (run1 > run0) going = constant(run0, run1, run_rho);
    run0 = run1 = 0;
  };
  walk_cells(qs, ds, invs, box.t0, box.t1, kVdbBlockSlots,
             [&](int sx, int sy, int sz, double t0, double t1) {
               uint16_t e = load<uint16_t>(table + 2 * static_cast<size_t>(slot_index(sx, sy, sz)));
               if (e & kTileBit) {
                 double rho = load<float>(tiles + 4 * static_cast<size_t>(e & ~kTileBit));
                 if (run1 > run0 && rho == run_rho && run1 == t0) {
                   run1 = t1;
                 } else {
                   flush();
                   run0 = t0, run1 = t1, run_rho = rho;
                 }
                 return going;
               }
               flush();
               if (!going || e == 0) return going;
               const unsigned char* rec = record(n, e - 1u);
               Vec3 org{static_cast<double>(sx * 8), static_cast<double>(sy * 8),
                        static_cast<double>(sz * 8)};
               Vec3 lo = org + Vec3{static_cast<double>(rec[kHullAt]),
                                    static_cast<double>(rec[kHullAt + 1]),
                                    static_cast<double>(rec[kHullAt + 2])};
               Vec3 hi = org + Vec3{static_cast<double>(rec[kHullAt + 3]),
                                    static_cast<double>(rec[kHullAt + 4]),
                                    static_cast<double>(rec[kHullAt + 5])};
               Interval iv;
               if (!slab_test(lo, hi, slab, t0, t1, &iv)) return true;
               double len = iv.t1 - iv.t0;
               if (!(len > 0)) return true;
               double leaf_step = step_t * load<float>(rec + kScaleAt);
               int steps = static_cast<int>(std::min(std::ceil(len / leaf_step), 1e6));
               if (steps < 1) steps = 1;
               double dt = len / steps;
               for (int i = 0; i < steps; ++i) {
                 double t = iv.t0 + (i + 0.5) * dt;
                 double rho = density(rec + kSamplesAt, qv + r.d * t - org);
                 if (rho > 0 && !emit(t, rho * dt)) return going = false;
               }
               return true;
             });
  if (going) flush();
}

}  // namespace

Node make_fog_block(std::array<int, 3> origin, Vec3 centre, Vec3 half, const Summary& summary,
                    std::span<const VdbFogTile> tiles, std::span<const VdbLeafSamples> leaves,
                    uint32_t material) {
  auto slot_of = [&](const std::array<int, 3>& o) {
    int s[3];
    for (size_t a = 0; a < 3; ++a) {
      int rel = o[a] - origin[a];
      if (rel < 0 || rel >= kVdbBlockDim || rel % kVdbLeafDim != 0)
        throw std::invalid_argument("a leaf or tile outside its fog block");
      s[a] = rel / kVdbLeafDim;
    }
    return slot_index(s[0], s[1], s[2]);
  };
  std::vector<uint16_t> table(kVdbSlotCount, 0);
  std::vector<float> values;  // distinct tile densities, in order of first use
  for (const VdbFogTile& t : tiles) {
    if (!(t.density > 0)) continue;
    auto it = std::find(values.begin(), values.end(), t.density);
    if (it == values.end()) values.push_back(t.density), it = values.end() - 1;
    table[static_cast<size_t>(slot_of(t.origin))] =
        static_cast<uint16_t>(kTileBit | (it - values.begin()));
  }
  struct Kept {
    std::array<float, kVdbLeafValues> samples;
    std::array<uint8_t, 6> hull;
    int slot;
    float scale;
  };
  std::vector<Kept> kept;
  for (const VdbLeafSamples& l : leaves) {
    Kept k;
    k.slot = slot_of(l.origin);
    float lo_v = kInfinity, hi_v = 0;
    for (int i = 0; i < kVdbLeafValues; ++i) {
      k.samples[static_cast<size_t>(i)] = std::max(l.values[static_cast<size_t>(i)], 0.0f);
      lo_v = std::min(lo_v, k.samples[static_cast<size_t>(i)]);
      hi_v = std::max(hi_v, k.samples[static_cast<size_t>(i)]);
    }
    int lo[3] = {8, 8, 8}, hi[3] = {0, 0, 0};
    for (int x = 0; x < kVdbLeafDim; ++x)
      for (int y = 0; y < kVdbLeafDim; ++y)
        for (int z = 0; z < kVdbLeafDim; ++z) {
          bool any = false;
          for (int c = 0; c < 8 && !any; ++c)
            any = l.at(x + (c >> 2), y + ((c >> 1) & 1), z + (c & 1)) > 0;
          if (!any) continue;
          int xyz[3] = {x, y, z};
          for (int a = 0; a < 3; ++a)
            lo[a] = std::min(lo[a], xyz[a]), hi[a] = std::max(hi[a], xyz[a] + 1);
        }
    if (lo[0] > hi[0]) continue;  // no density
    for (int a = 0; a < 3; ++a)
      k.hull[static_cast<size_t>(a)] = static_cast<uint8_t>(lo[a]),
      k.hull[static_cast<size_t>(3 + a)] = static_cast<uint8_t>(hi[a]);
    // How much the density varies, relative to its peak: where it hardly
    // does, the march may take longer steps.
    double variation = (hi_v - lo_v) / hi_v;
    k.scale = static_cast<float>(std::clamp(0.125 / std::max(variation, 1e-9), 1.0, kCoarsest));
    if (table[static_cast<size_t>(k.slot)] != 0)
      throw std::invalid_argument("a leaf and a tile in one slot of a fog block");
    kept.push_back(k);
    table[static_cast<size_t>(k.slot)] = static_cast<uint16_t>(kept.size());
  }
  Node out = block_terminal(TerminalKind::FogBrick, half, summary, material);
  size_t size =
      kHeader + (kTableBytes + tile_bytes(values.size())) / 8 + kept.size() * (kRecordBytes / 8);
  out.params.reserve(size);
  prefault(out.params.data(), size * sizeof(double));
  out.params.assign(size, 0.0);
  double* p = out.params.data();
  p[kKind] = kTableBlock;
  for (size_t a = 0; a < 3; ++a) p[kOffset + a] = centre[static_cast<int>(a)] - origin[a];
  p[kLeafCount] = static_cast<double>(kept.size());
  p[kTileCount] = static_cast<double>(values.size());
  unsigned char* b = bytes(out);
  std::memcpy(b, table.data(), kTableBytes);
  if (!values.empty()) std::memcpy(b + kTableBytes, values.data(), values.size() * 4);
  for (size_t i = 0; i < kept.size(); ++i) {
    unsigned char* rec = b + kTableBytes + tile_bytes(values.size()) + i * kRecordBytes;
    std::memcpy(rec + kSamplesAt, kept[i].samples.data(), kVdbLeafValues * 4);
    std::memcpy(rec + kHullAt, kept[i].hull.data(), 6);
    store<uint16_t>(rec + kSlotAt, static_cast<uint16_t>(kept[i].slot));
    store<float>(rec + kScaleAt, kept[i].scale);
  }
  return out;
}

Node make_uniform_fog(Vec3 half, const Summary& summary, float density, uint32_t material) {
  Node out = block_terminal(TerminalKind::FogBrick, half, summary, material);
  out.params.assign(kHeader, 0.0);
  out.params[kKind] = kUniformBlock;
  out.params[kDensity] = std::max(density, 0.0f);
  return out;
}

std::string check_fog_block(const Node& n) {
  if (n.params.size() < kHeader) return "a fog block without its header";
  const double* p = n.params.data();
  if (p[kKind] == kUniformBlock) {
    if (n.params.size() != kHeader || !(p[kDensity] >= 0) || !std::isfinite(p[kDensity]))
      return "a uniform fog block with a bad density";
    return "";
  }
  if (p[kKind] != kTableBlock) return "a fog block of an unknown kind";
  double leaves = p[kLeafCount], tiles = p[kTileCount];
  if (!(leaves >= 0 && leaves <= kVdbSlotCount && leaves == std::floor(leaves)) ||
      !(tiles >= 0 && tiles <= kVdbSlotCount && tiles == std::floor(tiles)))
    return "a fog block with bad counts";
  auto nl = static_cast<size_t>(leaves), nt = static_cast<size_t>(tiles);
  if (n.params.size() != kHeader + (kTableBytes + tile_bytes(nt)) / 8 + nl * (kRecordBytes / 8))
    return "a fog block whose size does not match its counts";
  for (size_t a = 0; a < 3; ++a)
    if (!std::isfinite(p[kOffset + a])) return "a fog block whose offset is not finite";
  const unsigned char* b = bytes(n);
  for (size_t s = 0; s < kVdbSlotCount; ++s) {
    uint16_t e = load<uint16_t>(b + 2 * s);
    if ((e & kTileBit) ? (e & ~kTileBit) >= nt : e > nl)
      return "a fog block whose table points nowhere";
  }
  for (size_t t = 0; t < nt; ++t) {
    float v = load<float>(b + kTableBytes + 4 * t);
    if (!(v >= 0) || !std::isfinite(v)) return "a fog block with a bad tile density";
  }
  for (size_t i = 0; i < nl; ++i) {
    const unsigned char* rec = record(n, i);
    uint16_t slot = load<uint16_t>(rec + kSlotAt);
    float scale = load<float>(rec + kScaleAt);
    if (slot >= kVdbSlotCount || load<uint16_t>(b + 2 * size_t{slot}) != i + 1 || !(scale >= 1) ||
        !(scale <= kCoarsest))
      return "a fog block whose table and leaves disagree";
    for (int a = 0; a < 3; ++a)
      if (rec[kHullAt + a] >= rec[kHullAt + 3 + a] || rec[kHullAt + 3 + a] > kVdbLeafDim)
        return "a fog block leaf with a bad hull";
  }
  return "";
}

void march_fog(const Node& n, const Ray& r, double tmin, double tmax, const FogMarch& m,
               const std::function<void(double, double)>& step) {
  walk_fog(n, r, tmin, tmax, m.step, false, [&](double t, double dl) {
    step(t, dl);
    return true;
  });
}

double fog_depth(const Node& n, const Ray& r, double tmin, double tmax, const FogMarch& m,
                 double enough) {
  double depth = 0;
  walk_fog(n, r, tmin, tmax, 2 * m.step, true, [&](double, double dl) {
    depth += dl;
    return depth <= enough;
  });
  return depth;
}

}  // namespace boxwood

#include "core/vdb_fog.h"

#include <algorithm>
#include <cmath>

namespace boxwood {

namespace {

constexpr size_t kHeader = 3;  // the position of sample (0,0,0) in the brick's frame
constexpr double kStep = 0.5;  // voxels

double sample(const Node& n, int x, int y, int z) {
  return packed_sample(n.params, kHeader,
                       static_cast<size_t>((x * kVdbSamples + y) * kVdbSamples + z));
}

// Trilinear density at a point of the brick's frame (clamped to its samples).
double density(const Node& n, Vec3 p) {
  Vec3 u = p - Vec3{n.params[0], n.params[1], n.params[2]};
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
    if (w > 0) r += w * sample(n, i[0] + dx, i[1] + dy, i[2] + dz);
  }
  return r;
}

}  // namespace

std::optional<Part> add_vdb_fog_brick(GraphBuilder& builder, const VdbLeafSamples& leaf,
                                      uint32_t material) {
  Vec3 lo{kInfinity, kInfinity, kInfinity}, hi = -lo;
  for (int x = 0; x < kVdbLeafDim; ++x)
    for (int y = 0; y < kVdbLeafDim; ++y)
      for (int z = 0; z < kVdbLeafDim; ++z) {
        bool any = false;
        for (int k = 0; k < 8 && !any; ++k) {
          any = leaf.at(x + (k >> 2), y + ((k >> 1) & 1), z + (k & 1)) > 0;
        }
        if (!any) continue;
        Vec3 c{static_cast<double>(x), static_cast<double>(y), static_cast<double>(z)};
        lo = vmin(lo, c);
        hi = vmax(hi, c + Vec3{1, 1, 1});
      }
  if (!(lo.x <= hi.x)) return std::nullopt;
  Vec3 o{static_cast<double>(leaf.origin[0]), static_cast<double>(leaf.origin[1]),
         static_cast<double>(leaf.origin[2])};
  Vec3 centre = (lo + hi) / 2;
  Node n;
  n.half = (hi - lo) / 2;
  n.material = material;
  n.params = {-centre.x, -centre.y, -centre.z};
  n.params.reserve(kHeader + kPackedSamples);
  std::array<float, kVdbLeafValues> density;
  for (size_t k = 0; k < density.size(); ++k) density[k] = std::max(leaf.values[k], 0.0f);
  pack_samples(density, &n.params);
  n.terminal = TerminalKind::FogBrick;
  // No surface: the area only weighs its summary, which nothing shades.
  return builder.terminal_box(std::move(n), o + centre, 0);
}

std::string check_fog_brick(const Node& n) {
  if (n.params.size() != kHeader + kPackedSamples)
    return "a fog brick has " + std::to_string(n.params.size()) + " numbers, not " +
           std::to_string(kHeader + kPackedSamples);
  return "";
}

void march_fog(const Node& n, const Ray& r, double tmin, double tmax,
               const std::function<void(double, double)>& step) {
  Interval iv;
  if (!slab_test(n.half, r, tmin, tmax, &iv)) return;
  double ta = std::max(iv.t0, tmin), tb = std::min(iv.t1, tmax);
  if (!(ta < tb)) return;
  double voxels = (tb - ta) * length(r.d);
  int steps = std::max(1, static_cast<int>(std::ceil(voxels / kStep)));
  double dt = (tb - ta) / steps;
  for (int i = 0; i < steps; ++i) {
    double t = ta + (i + 0.5) * dt;
    double d = density(n, r.at(t));
    if (d > 0) step(t, d * dt);
  }
}

}  // namespace boxwood

#include "scenes/auto_share.h"

#include <cmath>
#include <unordered_map>

#include "scenes/principal_axes.h"

namespace boxwood {

namespace {

struct Pose {
  Affine to_canonical;    // x = A (p − c) / s
  Affine from_canonical;  // its inverse
  double radius = 0;      // s, the RMS distance from the mean
  bool ok = false;
};

// Axes fixed by the piece's own vertex order, for pieces whose principal axes
// are ambiguous (equal spreads, or a symmetric spread along an axis).
std::array<Vec3, 3> anchor_axes(const Piece& p, Vec3 c, double s) {
  Vec3 a0{1, 0, 0}, a1{0, 1, 0};
  for (Vec3 q : p.points)
    if (length(q - c) > 0.5 * s) {
      a0 = normalize(q - c);
      break;
    }
  Vec3 best{0, 0, 0};
  for (Vec3 q : p.points) {
    Vec3 perp = (q - c) - a0 * dot(q - c, a0);
    if (length(perp) > 0.25 * s) {
      best = perp;
      break;
    }
    if (length(perp) > length(best)) best = perp;
  }
  if (length(best) > 0)
    a1 = normalize(best);
  else
    a1 = normalize(std::fabs(a0.x) < 0.9 ? cross(a0, {1, 0, 0}) : cross(a0, {0, 1, 0}));
  return {a0, a1, cross(a0, a1)};
}

Pose pose_of(const Piece& p) {
  Pose pose;
  if (p.points.empty()) return pose;
  Moments m;
  for (Vec3 q : p.points) m.add(q);
  Vec3 c = m.mean();
  double ss = 0;
  for (Vec3 q : p.points) ss += dot(q - c, q - c);
  double n = static_cast<double>(p.points.size());
  double s = std::sqrt(ss / n);
  if (!(s > 0) || !std::isfinite(s)) return pose;
  Axes ax = m.axes();
  const auto& l = ax.spread;
  bool clear = l[0] - l[1] > 1e-4 * l[0] && l[1] - l[2] > 1e-4 * l[0];
  for (size_t k = 0; k < 2 && clear; ++k) {
    double m3 = 0;
    for (Vec3 q : p.points) m3 += std::pow(dot(q - c, ax.axis[k]) / s, 3);
    if (std::fabs(m3) < 1e-4 * n) clear = false;
    if (m3 < 0) ax.axis[k] = -ax.axis[k];
  }
  std::array<Vec3, 3> a =
      clear ? std::array<Vec3, 3>{ax.axis[0], ax.axis[1], cross(ax.axis[0], ax.axis[1])}
            : anchor_axes(p, c, s);
  for (size_t r = 0; r < 3; ++r)
    pose.to_canonical.m[r] = {a[r].x / s, a[r].y / s, a[r].z / s, -dot(a[r], c) / s};
  auto inv = pose.to_canonical.inverse();
  if (!inv) return pose;
  pose.from_canonical = *inv;
  pose.radius = s;
  pose.ok = true;
  return pose;
}

bool match_posed(const Piece& from, const Pose& pf, const Piece& to, const Pose& pt,
                 double tolerance, Affine* place) {
  if (!pf.ok || !pt.ok || from.points.size() != to.points.size() || from.topology != to.topology ||
      from.normals.size() != to.normals.size())
    return false;
  Affine a = compose(pt.from_canonical, pf.to_canonical);
  double limit = tolerance * pt.radius;
  for (size_t i = 0; i < from.points.size(); ++i)
    if (length(a.point(from.points[i]) - to.points[i]) > limit) return false;
  for (size_t i = 0; i < from.normals.size(); ++i) {
    Vec3 nf = from.normals[i], nt = to.normals[i];
    bool zf = length(nf) == 0, zt = length(nt) == 0;
    if (zf != zt) return false;
    if (!zf && length(normalize(a.vector(nf)) - normalize(nt)) > 1e-6) return false;
  }
  *place = a;
  return true;
}

uint64_t mix(uint64_t h, uint64_t v) {
  h ^= v + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
  return h * 0xBF58476D1CE4E5B9ull;
}

// Equal for copies (up to a rare miss at a quantisation step, which only
// costs a missed share): sizes, topology, and the first vertices' canonical
// positions on a coarse grid.
uint64_t coarse_key(const Piece& p, const Pose& pose) {
  uint64_t h = mix(p.points.size(), p.normals.size());
  for (uint32_t t : p.topology) h = mix(h, t);
  for (size_t i = 0; i < std::min<size_t>(4, p.points.size()); ++i) {
    Vec3 x = pose.to_canonical.point(p.points[i]);
    for (int k = 0; k < 3; ++k)
      h = mix(h, static_cast<uint64_t>(std::llround(x[k] * 64) + (1 << 20)));
  }
  return h;
}

}  // namespace

bool match_pieces(const Piece& from, const Piece& to, double tolerance, Affine* place) {
  return match_posed(from, pose_of(from), to, pose_of(to), tolerance, place);
}

Copies find_copies(std::span<const Piece> pieces, const ShareOptions& o) {
  constexpr size_t kCandidates = 16;  // compared per key, so a bad key cannot go quadratic
  Copies out;
  out.original.resize(pieces.size());
  out.place.resize(pieces.size());
  std::vector<Pose> poses(pieces.size());
  std::unordered_map<uint64_t, std::vector<uint32_t>> firsts;
  for (size_t i = 0; i < pieces.size(); ++i) {
    poses[i] = pose_of(pieces[i]);
    out.original[i] = static_cast<uint32_t>(i);
    if (!poses[i].ok) continue;
    std::vector<uint32_t>& bucket = firsts[coarse_key(pieces[i], poses[i])];
    bool found = false;
    for (uint32_t r : bucket) {
      if (match_posed(pieces[r], poses[r], pieces[i], poses[i], o.tolerance, &out.place[i])) {
        out.original[i] = r;
        ++out.copies;
        found = true;
        break;
      }
    }
    if (!found && bucket.size() < kCandidates) bucket.push_back(static_cast<uint32_t>(i));
  }
  return out;
}

}  // namespace boxwood

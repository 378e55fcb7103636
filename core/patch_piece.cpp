#include "core/patch_piece.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace boxwood {

namespace {

struct Flat2 {
  double x = 0, y = 0;
};
Flat2 operator+(Flat2 a, Flat2 b) {
  return {a.x + b.x, a.y + b.y};
}
Flat2 operator-(Flat2 a, Flat2 b) {
  return {a.x - b.x, a.y - b.y};
}
Flat2 operator*(Flat2 a, double s) {
  return {a.x * s, a.y * s};
}
double dot2(Flat2 a, Flat2 b) {
  return a.x * b.x + a.y * b.y;
}
double cross2(Flat2 a, Flat2 b) {
  return a.x * b.y - a.y * b.x;
}

// Coordinates across the ray: a point is slid along the ray's direction onto
// the plane through its origin normal to its major axis k, so the ray itself
// is (0, 0) and meeting it is two equations in (u, v).
struct Across {
  int k = 0, i = 1, j = 2;
  double si = 0, sj = 0;  // d_i / d_k, d_j / d_k
  Vec3 o;

  explicit Across(const Ray& r) : o(r.o) {
    Vec3 a = abs(r.d);
    k = a.x >= a.y ? (a.x >= a.z ? 0 : 2) : (a.y >= a.z ? 1 : 2);
    i = (k + 1) % 3;
    j = (k + 2) % 3;
    si = r.d[i] / r.d[k];
    sj = r.d[j] / r.d[k];
  }
  Flat2 vector(Vec3 v) const { return {v[i] - v[k] * si, v[j] - v[k] * sj}; }
  Flat2 point(Vec3 p) const { return vector(p - o); }
};

double clamp01(double x) {
  return std::min(1.0, std::max(0.0, x));
}

// Newton from (u, v) of the piece's [0, 1]²: the hit inside the piece's
// square (Hit); a crossing elsewhere, or none within the iterations
// (Elsewhere); or lost: the ray leaving the surface's neighbourhood, as one
// that misses it does (Lost).
enum class Newton { Hit, Elsewhere, Lost };
Newton newton(const BezierPatch& surface, const FlatPiece& piece, double u, double v, const Ray& r,
              const Across& x, double tmin, double tmax, double precision, PieceHit* hit) {
  const double u0 = piece.u0, v0 = piece.v0, w = piece.w;
  double uu = u0 + w * u, vv = v0 + w * v;
  constexpr int kIterations = 10;
  for (int it = 0;; ++it) {
    SurfacePoint s = evaluate_derivatives(surface, uu, vv);
    Flat2 g = x.point(s.p);
    if (std::fabs(g.x) <= precision && std::fabs(g.y) <= precision) {
      // Inside the piece's own square (with a hair of overlap, so that a ray
      // along a seam between two such pieces is not lost between them).
      double eps = 1e-9 * w;
      if (uu < u0 - eps || uu > u0 + w + eps || vv < v0 - eps || vv > v0 + w + eps)
        return Newton::Elsewhere;
      double t = (s.p[x.k] - r.o[x.k]) / r.d[x.k];
      if (!(t >= tmin && t <= tmax)) return Newton::Elsewhere;
      *hit = {t, std::min(u0 + w, std::max(u0, uu)), std::min(v0 + w, std::max(v0, vv))};
      return Newton::Hit;
    }
    if (it == kIterations) return Newton::Elsewhere;
    Flat2 su = x.vector(s.du), sv = x.vector(s.dv);
    double det = cross2(su, sv);
    if (!(std::fabs(det) > 0)) return Newton::Lost;
    double du = -(sv.y * g.x - sv.x * g.y) / det, dv = -(su.x * g.y - su.y * g.x) / det;
    // Steps of at most a quarter of the piece: a ray that misses the surface
    // sends Newton away rather than through it.
    double step = std::max(std::fabs(du), std::fabs(dv)), limit = 0.25 * w;
    if (!(step <= limit)) {
      if (!std::isfinite(step)) return Newton::Lost;
      du *= limit / step;
      dv *= limit / step;
    }
    uu += du;
    vv += dv;
    if (uu < u0 - w || uu > u0 + 2 * w || vv < v0 - w || vv > v0 + 2 * w) return Newton::Lost;
  }
}

// De Casteljau at t on four control points across the ray: they become
// those of the part over [0, t], or over [t, 1] when `right`.
void cut(Flat2 c[4], double t, bool right) {
  auto lerp = [t](Flat2 p, Flat2 q) { return p + (q - p) * t; };
  Flat2 ab = lerp(c[0], c[1]), bc = lerp(c[1], c[2]), cd = lerp(c[2], c[3]);
  Flat2 abc = lerp(ab, bc), bcd = lerp(bc, cd), mid = lerp(abc, bcd);
  if (right) {
    c[0] = mid, c[1] = bcd, c[2] = cd;
  } else {
    c[1] = ab, c[2] = abc, c[3] = mid;
  }
}

// The same cubic over [a, b] ⊂ [0, 1]: cut at a, then at where b falls in
// what is left.
void segment(Flat2 c[4], double a, double b) {
  if (a > 0) cut(c, a, true);
  double t = a < 1 ? (b - a) / (1 - a) : 1;
  if (t < 1) cut(c, t, false);
}

// No point of the surface over the piece's square comes within `precision`
// of the ray, so Newton can find no hit from any start: the control points
// of that part of the surface, across the ray (cut from the surface's by de
// Casteljau there: the projection is affine), all lie beyond that on one
// side of a line, and the part is in their convex hull. The lines tried: the
// axes, and the piece's own u and v directions (a piece seen edge-on, as
// grazing pieces are, is a thin sliver along one of them). A hit has
// |g.x|, |g.y| ≤ precision, so |g·e| ≤ precision·(|e.x| + |e.y|) for any e;
// the margin adds the rounding and the hair of overlap Newton allows past the
// square.
bool misses_hull(const BezierPatch& surface, const FlatPiece& piece, const Across& x,
                 double precision) {
  Flat2 g[4][4];
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) g[i][j] = x.point(surface.at(i, j));
  if (piece.w < 1) {  // the piece's square: its u range, then its v range
    for (int j = 0; j < 4; ++j) {
      Flat2 c[4] = {g[0][j], g[1][j], g[2][j], g[3][j]};
      segment(c, piece.u0, piece.u0 + piece.w);
      for (int i = 0; i < 4; ++i) g[i][j] = c[i];
    }
    for (auto& row : g) segment(row, piece.v0, piece.v0 + piece.w);
  }
  Flat2 along_u = g[3][0] - g[0][0] + (g[3][3] - g[0][3]);
  Flat2 along_v = g[0][3] - g[0][0] + (g[3][3] - g[3][0]);
  Flat2 axes[4] = {{1, 0}, {0, 1}, {-along_u.y, along_u.x}, {-along_v.y, along_v.x}};
  double lo[4], hi[4], magnitude = 0;
  for (int k = 0; k < 4; ++k) lo[k] = kInfinity, hi[k] = -kInfinity;
  for (const auto& row : g)
    for (const Flat2& p : row) {
      magnitude = std::max({magnitude, std::fabs(p.x), std::fabs(p.y)});
      for (int k = 0; k < 4; ++k) {
        double s = dot2(p, axes[k]);
        lo[k] = std::min(lo[k], s);
        hi[k] = std::max(hi[k], s);
      }
    }
  double size = std::max(hi[0] - lo[0], hi[1] - lo[1]);
  for (int k = 0; k < 4; ++k) {
    double e = std::fabs(axes[k].x) + std::fabs(axes[k].y);
    if (!(e > 0) || !std::isfinite(e)) continue;
    double margin = e * (precision + 1e-6 * size + 1e-12 * magnitude);
    if (lo[k] > margin || hi[k] < -margin) return true;
  }
  return false;
}

}  // namespace

bool intersect_surface(const BezierPatch& surface, const FlatPiece& piece, double u, double v,
                       const Ray& r, double tmin, double tmax, double precision, PieceHit* hit) {
  Across x(r);
  if (!(std::fabs(r.d[x.k]) > 0)) return false;
  // Most grazing rays near a silhouette pass the surface by: decided by the
  // hull without a Newton step (about 15 evaluations each, retries included).
  if (misses_hull(surface, piece, x, precision)) return false;
  // From the flat piece's hit; where the surface curls (a rim), Newton may
  // go from there to the ray's other crossing, outside the piece: then from
  // the piece's centre and the centres of its quarters. The first that lands
  // inside the square is kept, so the result depends only on the ray and the
  // piece. A ray that Newton loses from the first start is taken to miss
  // (most grazing rays near a silhouette do): retrying those doubled the
  // time of a coarse --tol.
  Newton first = newton(surface, piece, u, v, r, x, tmin, tmax, precision, hit);
  if (first != Newton::Elsewhere) return first == Newton::Hit;
  for (const auto& [su, sv] : {std::pair{0.5, 0.5}, std::pair{0.25, 0.25}, std::pair{0.75, 0.25},
                               std::pair{0.25, 0.75}, std::pair{0.75, 0.75}})
    if (newton(surface, piece, su, sv, r, x, tmin, tmax, precision, hit) == Newton::Hit)
      return true;
  return false;
}

PieceMeet intersect_piece(const FlatPiece& p, const Ray& r, double tmin, double tmax,
                          PieceHit* hit) {
  Across x(r);
  if (!(std::fabs(r.d[x.k]) > 0)) return PieceMeet::Miss;
  Vec3 eu0 = p.c10 - p.c00, eu1 = p.c11 - p.c01, ev0 = p.c01 - p.c00, ev1 = p.c11 - p.c10;
  double lu2 = std::max(dot(eu0, eu0), dot(eu1, eu1)), lv2 = std::max(dot(ev0, ev0), dot(ev1, ev1));
  // The corners are stored as floats in their sub-patch's frame: neighbours
  // computed in other frames may disagree by this much.
  double slack = 1e-6 * std::sqrt(std::max(lu2, lv2));
  Vec3 n = cross(p.c11 - p.c00, p.c01 - p.c10);
  double dd = dot(r.d, r.d), nn = dot(n, n), dn = dot(r.d, n);
  double sin2 = nn > 0 ? dn * dn / (dd * nn) : 0;
  double skirt = kInfinity;
  if (sin2 > 0) skirt = p.deviation * (1 + std::sqrt(std::max(0.0, 1 - sin2) / sin2)) + slack;
  bool grazing = !(skirt * skirt <= kGrazingSkirt * kGrazingSkirt * std::min(lu2, lv2));

  // The bilinear patch across the ray: a + u·b + v·c + u·v·e = (0, 0), a
  // quadratic in v once u is eliminated.
  Flat2 q00 = x.point(p.c00), q10 = x.point(p.c10), q01 = x.point(p.c01), q11 = x.point(p.c11);
  Flat2 a = q00, b = q10 - q00, c = q01 - q00, e = q11 - q10 - q01 + q00;
  double qa = cross2(c, e), qb = cross2(a, e) + cross2(c, b), qc = cross2(a, b);
  double roots[2];
  int nroots = 0;
  if (qa == 0) {
    if (qb != 0) roots[nroots++] = -qc / qb;
  } else {
    double disc = qb * qb - 4 * qa * qc;
    if (disc >= 0) {
      double s = -0.5 * (qb + std::copysign(std::sqrt(disc), qb));
      roots[nroots++] = s / qa;
      if (s != 0) roots[nroots++] = qc / s;
    }
  }
  Vec3 twist = p.c00 - p.c10 - p.c01 + p.c11;
  double best_t = kInfinity, best_u = 0.5, best_v = 0.5;
  bool start_found = false;
  for (int k = 0; k < nroots; ++k) {
    double v = roots[k];
    Flat2 den = b + e * v;
    double den2 = dot2(den, den);
    if (!std::isfinite(v) || !(den2 > 0)) continue;
    double u = -dot2(a + c * v, den) / den2;
    if (grazing) {
      // A start for Newton near the piece.
      if (!start_found && u > -1 && u < 2 && v > -1 && v < 2) {
        best_u = std::min(1.25, std::max(-0.25, u));
        best_v = std::min(1.25, std::max(-0.25, v));
        start_found = true;
      }
      continue;
    }
    if (u < 0 || u > 1 || v < 0 || v > 1) {
      // On the skirt? Its width in parameter units where the ray crosses.
      double lu_here = length(eu0 + twist * v), lv_here = length(ev0 + twist * u);
      double mu = lu_here > 0 ? skirt / lu_here : kInfinity;
      double mv = lv_here > 0 ? skirt / lv_here : kInfinity;
      if (u < -mu || u > 1 + mu || v < -mv || v > 1 + mv) continue;
    }
    Vec3 at = bilinear(p.c00, p.c10, p.c01, p.c11, u, v);
    double t = (at[x.k] - r.o[x.k]) / r.d[x.k];
    if (!(t >= tmin && t <= tmax) || t >= best_t) continue;
    best_t = t;
    best_u = clamp01(u);
    best_v = clamp01(v);
  }
  if (grazing) {
    hit->u = best_u;
    hit->v = best_v;
    return PieceMeet::Grazing;
  }
  if (best_t == kInfinity) return PieceMeet::Miss;
  *hit = {best_t, p.u0 + p.w * best_u, p.v0 + p.w * best_v};
  return PieceMeet::Hit;
}

}  // namespace boxwood

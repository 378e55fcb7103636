// Where the subdivision of a bicubic patch stops: a flat piece. A sub-patch that
// is flat to within the tolerance is replaced by the bilinear patch through its
// four corners (points of the surface); a ray is intersected with that, and
// what shading needs is evaluated on the bicubic at the hit's (u, v).
//
// How the pieces stay within tolerance of the surface, for any mix of depths:
// the surface is within `deviation` δ of its piece at the same (u, v)
// (bilinear_deviation). A ray that meets the surface at angle α to the piece
// meets the piece's plane at most δ·(1 + cot α) away along it, so each piece
// accepts hits out to that distance beyond its edges (a skirt): every ray that
// meets the surface meets some piece, whichever depths its neighbours stopped
// at — no cracks at seams between pieces of different depth. What the skirt
// adds beyond the surface's own boundary is at most δ·(sin α + cos α) ≤ √2·δ
// across the ray. Where the ray is nearly parallel to a piece, the skirt would
// be long and the piece's outline would be the silhouette; there the hit is
// found on the bicubic itself (Newton from the piece), inside the piece's own
// square of parameters, so silhouettes are those of the surface.
#pragma once
#include "core/bezier.h"

namespace boxwood {

// A piece: the bilinear patch through corners c00, c10, c01, c11, standing
// for the part of a surface over the parameter square [u0, u0 + w] ×
// [v0, v0 + w], which is within `deviation` δ of it.
struct FlatPiece {
  Vec3 c00, c10, c01, c11;
  double deviation = 0;
  double u0 = 0, v0 = 0, w = 1;
};

struct PieceHit {
  double t = kInfinity;
  double u = 0, v = 0;  // in the surface's parameters, inside the piece's square
};

// Past this skirt (as a fraction of the piece's shorter side) a ray counts as
// grazing the piece and is intersected with the surface instead.
constexpr double kGrazingSkirt = 0.25;

// The ray meets the piece within [tmin, tmax] (`hit`), misses it, or grazes
// it: then the hit is to be found on the surface, by intersect_surface from
// (u, v) (set in `hit`, in the piece's own [0, 1]² coordinates).
enum class PieceMeet { Miss, Hit, Grazing };
PieceMeet intersect_piece(const FlatPiece& piece, const Ray& r, double tmin, double tmax,
                          PieceHit* hit);

// Newton on the surface: the ray's hit with `surface` inside the piece's
// square, starting from (u, v) of the piece's [0, 1]². `precision` (in the
// ray's frame) is how close the surface must come to the ray.
bool intersect_surface(const BezierPatch& surface, const FlatPiece& piece, double u, double v,
                       const Ray& r, double tmin, double tmax, double precision, PieceHit* hit);

}  // namespace boxwood

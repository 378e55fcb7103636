// Bicubic Bézier patches: evaluation, de Casteljau splitting, and the tight
// oriented box the paper asks for.
#pragma once
#include <array>

#include "core/ray.h"

namespace boxwood {

// Control points P[i][j] stored as p[4 i + j]; i runs along u, j along v.
struct BezierPatch {
  std::array<Vec3, 16> p;

  Vec3 at(int i, int j) const { return p[static_cast<size_t>(4 * i + j)]; }
};

Vec3 evaluate(const BezierPatch& b, double u, double v);
// The point and its two partial derivatives at (u, v).
struct SurfacePoint {
  Vec3 p, du, dv;
};
SurfacePoint evaluate_derivatives(const BezierPatch& b, double u, double v);
// ∂/∂u × ∂/∂v, normalised; at a collapsed edge (the teapot's lid and base) the
// normal is taken just inside the patch instead.
Vec3 patch_normal(const BezierPatch& b, double u, double v);

// The four sub-patches at u = ½, v = ½: [u-low v-low, u-low v-high, u-high v-low, u-high v-high].
std::array<BezierPatch, 4> split4(const BezierPatch& b);
// split4(b)[q] alone, computed the same way (the same bits).
BezierPatch quarter(const BezierPatch& b, int q);

// A frame fitted to the patch — x along ∂/∂u at its centre, z along its normal —
// and the half-extents of its control points in that frame, centred. The
// convex hull property makes this box contain the surface.
struct OrientedBox {
  Affine to_frame;  // patch coordinates → the box's centred frame
  Vec3 half;
};
OrientedBox fit_box(const BezierPatch& b);

BezierPatch transformed(const BezierPatch& b, const Affine& a);

// How far the patch may be from the bilinear patch through its four corners:
// the largest distance between a control point P_ij and the bilinear patch at
// (i/3, j/3). The difference of the two surfaces is a bicubic whose control
// points are those differences, so by the convex hull property no point of the
// patch is farther than this from the bilinear patch at the same (u, v).
double bilinear_deviation(const BezierPatch& b);

// The bilinear patch through corners c00, c10, c01, c11 (at (u, v) = (0,0),
// (1,0), (0,1), (1,1)).
inline Vec3 bilinear(Vec3 c00, Vec3 c10, Vec3 c01, Vec3 c11, double u, double v) {
  return c00 * ((1 - u) * (1 - v)) + c10 * (u * (1 - v)) + c01 * ((1 - u) * v) + c11 * (u * v);
}

}  // namespace boxwood

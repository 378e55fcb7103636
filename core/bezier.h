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
// ∂/∂u × ∂/∂v, normalised; at a collapsed edge (the teapot's lid and base) the
// normal is taken just inside the patch instead.
Vec3 patch_normal(const BezierPatch& b, double u, double v);

// The four sub-patches at u = ½, v = ½: [u-low v-low, u-low v-high, u-high v-low, u-high v-high].
std::array<BezierPatch, 4> split4(const BezierPatch& b);

// A frame fitted to the patch — x along ∂/∂u at its centre, z along its normal —
// and the half-extents of its control points in that frame, centred. The
// convex hull property makes this box contain the surface.
struct OrientedBox {
  Affine to_frame;  // patch coordinates → the box's centred frame
  Vec3 half;
};
OrientedBox fit_box(const BezierPatch& b);

BezierPatch transformed(const BezierPatch& b, const Affine& a);

}  // namespace boxwood

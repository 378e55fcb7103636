// Where a ray meets a terminal node, in the node's own frame. One function
// serves the hierarchy search and the brute-force reference, so the two can
// differ only in which terminals they try.
#pragma once
#include <span>

#include "core/node.h"

namespace boxwood {

// A flat terminal is hit where the ray crosses its plane inside the rectangle
// and its extra bounds; a ray in the plane (edge-on) sees no area and misses.
// A point-box is hit where the ray enters it; a ray that starts inside leaves
// it without a hit, so a ray leaving a surface cannot hit that surface again.
//
// Most terminals are one surface, named by their path from the root. A VDB
// leaf's cell array holds many: `part` gets the one hit, which is surface
// extend_path(path, part) (terminal_surface), and the surface `exclude` (the
// one a secondary ray leaves) is never hit.
struct TerminalHit {
  double t = kInfinity;
  uint32_t part = 0;
};
bool intersect_terminal(const Node& n, const Ray& r, double tmin, double tmax, uint64_t path,
                        uint64_t exclude, TerminalHit* hit);
// The same for a terminal that is known to be one surface (no exclusion).
bool intersect_terminal(const Node& n, const Ray& r, double tmin, double tmax, double* t);
uint64_t terminal_surface(const Node& n, uint64_t path, uint32_t part);

// The shading normal at the hit: the data's normal, the normal plane's
// (interpolated vertex normals, below) or, for a voxel cell, the field's
// gradient.
Vec3 surface_normal(const Node& n, const Ray& r, const TerminalHit& hit);

// How far the surface may be from the hit, in the units of t: 0 for exact
// terminals, the box's diagonal for a voxel cell (secondary rays clear it).
double terminal_uncertainty(const Node& n, const Ray& r, const TerminalHit& hit);

// The geometric normal in the node's frame, given the hit's shading normal
// (surface_normal): that same normal for a voxel cell (the field's gradient is
// all the geometry a cell has), the flat axis for a flat box, else the data's.
Vec3 geometric_normal(const Node& n, Vec3 shading);
// The same for a terminal of one surface.
Vec3 geometric_normal(const Node& n);

// Interpolated vertex normals on a flat terminal: the normal varies linearly
// over the face, n(u, v) = n0 + u·gu + v·gv in the face's coordinates (those
// of intersect_terminal), held in `params` as n0, gu, gv (9 numbers).
constexpr size_t kNormalPlaneParams = 9;

// Fits the normal plane of a flat terminal to the normals at its corners
// (points in the node's frame): exact for a triangle, least squares for a
// polygon. Leaves the node as it is when the corners are collinear or the node
// is not flat.
void set_normal_plane(Node& n, std::span<const Vec3> corners, std::span<const Vec3> normals);

}  // namespace boxwood

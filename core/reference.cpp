#include "core/reference.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "core/terminal.h"

namespace boxwood {

namespace {

struct Enumerator {
  NodeSource& nodes;
  size_t max_instances;
  std::vector<TerminalInstance> out;

  void walk(const NodePtr& node, const Affine& world_to_local, uint64_t path, int depth) {
    if (depth > kMaxDepth)
      throw std::runtime_error("hierarchy deeper than " + std::to_string(kMaxDepth) +
                               " levels (a cycle?)");
    if (node->kind == NodeKind::Terminal) {
      if (out.size() >= max_instances)
        throw std::length_error("more than " + std::to_string(max_instances) +
                                " terminal instances");
      out.push_back({node, world_to_local, path, depth});
      return;
    }
    for (size_t i = 0; i < node->children.size(); ++i) {
      NodeId id = node->children.id(i);
      // An expansion's children live inside it: alias them to their owner.
      NodePtr child =
          node->inline_children.empty() ? nodes.get(id) : NodePtr(node, &node->inline_children[i]);
      if (child->kind == NodeKind::Deferred) child = nodes.expand(id, *child);
      walk(child, compose(node->children.to_child(i), world_to_local), extend_path(path, i),
           depth + 1);
    }
  }
};

// Where the ray meets one instance, as the Tracer would meet it.
bool instance_hit(const TerminalInstance& inst, const Ray& world, double tmin, double tmax,
                  uint64_t exclude, TerminalHit* th) {
  return intersect_terminal(*inst.node, transform(inst.world_to_local, world), tmin, tmax,
                            inst.surface, exclude, th);
}

// The hit record of it, as the Tracer would record it.
Hit hit_record(const TerminalInstance& inst, const Ray& world, const TerminalHit& th) {
  Hit h;
  h.t = th.t;
  TerminalSurface at =
      terminal_surface(*inst.node, transform(inst.world_to_local, world), th, inst.surface);
  h.normal = normalize(inst.world_to_local.transpose_vector(at.normal));
  h.geom_normal = normalize(inst.world_to_local.transpose_vector(at.geom_normal));
  h.material = at.material;
  h.surface = at.surface;
  h.depth = inst.depth;
  return h;
}

}  // namespace

std::vector<TerminalInstance> terminal_instances(const Scene& scene, size_t max_instances) {
  Enumerator e{*scene.nodes, max_instances, {}};
  NodePtr root = scene.nodes->get(scene.root.child);
  if (root->kind == NodeKind::Deferred) root = scene.nodes->expand(scene.root.child, *root);
  e.walk(root, scene.root.to_child, kRootPath, 0);
  return std::move(e.out);
}

ReferenceTracer::ReferenceTracer(const Scene& scene)
    : scene_(scene), instances_(terminal_instances(scene)) {}

Hit ReferenceTracer::nearest(const Ray& world, double tmin, double tmax, uint64_t exclude) const {
  Hit best;
  for (const TerminalInstance& inst : instances_) {
    TerminalHit th;
    if (instance_hit(inst, world, tmin, tmax, exclude, &th) && th.t < best.t)
      best = hit_record(inst, world, th);
  }
  return best;
}

double ReferenceTracer::hit_t(uint64_t surface, const Ray& world, double tmin, double tmax) const {
  for (const TerminalInstance& inst : instances_) {
    Ray local = transform(inst.world_to_local, world);
    // A face array's faces are named below its path.
    if (inst.node->terminal == TerminalKind::FaceArray) {
      for (uint32_t p = 0; p < inst.node->faces.size(); ++p)
        if (extend_path(inst.surface, p) == surface)
          return intersect_part(*inst.node, local, tmin, tmax, p);
    } else if (inst.surface == surface) {
      return intersect_part(*inst.node, local, tmin, tmax, 0);
    }
  }
  return kInfinity;
}

double ReferenceTracer::transmittance(const Ray& world, double tmin, double tmax,
                                      uint64_t exclude) const {
  double transmit = 1;
  for (const TerminalInstance& inst : instances_)
    attenuate_through(*inst.node, transform(inst.world_to_local, world), tmin, tmax, inst.surface,
                      exclude, scene_.materials, &transmit);
  return transmit;
}

// ---------------------------------------------------------------------------
// The world-space analytic reference, in long double.

namespace {

using Real = long double;

struct V {
  Real x, y, z;
};

V lift(Vec3 a) {
  return {a.x, a.y, a.z};
}
V operator+(V a, V b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
V operator-(V a, V b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
V operator*(V a, Real s) {
  return {a.x * s, a.y * s, a.z * s};
}
Real dot(V a, V b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
V cross(V a, V b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
Vec3 unit(V a) {
  Real l = std::sqrt(dot(a, a));
  return {static_cast<double>(a.x / l), static_cast<double>(a.y / l), static_cast<double>(a.z / l)};
}

double flat_hit(V c, V au, V av, V o, V d, double tmin, double tmax, Vec3* normal) {
  V n = cross(au, av);
  Real dn = dot(n, d);
  if (dn == 0) return kInfinity;  // edge-on: no area seen
  Real t = dot(n, c - o) / dn;
  if (!(t >= tmin && t <= tmax)) return kInfinity;
  // Coordinates in the (au, av) basis, through its dual basis in the plane.
  V q = o - c + d * t;
  V bu = cross(av, n), bv = cross(n, au);
  Real su = dot(bu, q) / dot(bu, au), sv = dot(bv, q) / dot(bv, av);
  if (std::fabs(su) > 1 || std::fabs(sv) > 1) return kInfinity;
  if (normal) *normal = unit(dn > 0 ? n * -1 : n);
  return static_cast<double>(t);
}

double solid_hit(const std::array<V, 3>& a, V c, V o, V d, double tmin, double tmax, Vec3* normal) {
  Real det = dot(a[0], cross(a[1], a[2]));
  if (det == 0) return kInfinity;
  constexpr Real inf = std::numeric_limits<Real>::infinity();
  Real t0 = -inf, t1 = inf;
  V entry_normal{0, 0, 0};
  for (int i = 0; i < 3; ++i) {
    V b = cross(a[(i + 1) % 3], a[(i + 2) % 3]) * (1 / det);  // dual: b·a[i] = 1
    Real p = dot(b, o - c), q = dot(b, d);
    if (q == 0) {
      if (std::fabs(p) > 1) return kInfinity;
      continue;
    }
    Real tn = (-1 - p) / q, tf = (1 - p) / q;
    if (tn > tf) std::swap(tn, tf);
    if (tn > t0) {
      t0 = tn;
      entry_normal = q > 0 ? b * -1 : b;  // the face the ray enters by faces its origin
    }
    t1 = std::min(t1, tf);
  }
  if (t0 > t1 || !(t0 >= tmin && t0 <= tmax)) return kInfinity;
  if (normal) *normal = unit(entry_normal);
  return static_cast<double>(t0);
}

}  // namespace

WorldBox world_box(const Affine& local_to_world, Vec3 half) {
  WorldBox b;
  b.centre = local_to_world.translation();
  for (int i = 0; i < 3; ++i) b.axis[i] = local_to_world.column(i) * half[i];
  return b;
}

double world_hit(const WorldBox& box, const Ray& r, double tmin, double tmax, Vec3* normal) {
  std::array<V, 3> a{lift(box.axis[0]), lift(box.axis[1]), lift(box.axis[2])};
  V c = lift(box.centre), o = lift(r.o), d = lift(r.d);
  for (int k = 0; k < 3; ++k) {
    if (dot(a[k], a[k]) == 0)
      return flat_hit(c, a[(k + 1) % 3], a[(k + 2) % 3], o, d, tmin, tmax, normal);
  }
  return solid_hit(a, c, o, d, tmin, tmax, normal);
}

}  // namespace boxwood

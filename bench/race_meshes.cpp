#include "bench/race_meshes.h"
#include "base/hash.h"

#include <cmath>
#include <unordered_map>

#include "core/reference.h"

namespace boxwood::race {

void add_triangle(Triangles* t, Vec3 a, Vec3 b, Vec3 c) {
  uint32_t n = static_cast<uint32_t>(t->v.size());
  t->v.insert(t->v.end(), {a, b, c});
  t->f.push_back({n, n + 1, n + 2});
}

namespace {

// Trilinear value noise in [-1, 1].
double noise(Vec3 p, uint64_t seed) {
  double fx = std::floor(p.x), fy = std::floor(p.y), fz = std::floor(p.z);
  auto x = static_cast<int64_t>(fx), y = static_cast<int64_t>(fy), z = static_cast<int64_t>(fz);
  double u = p.x - fx, v = p.y - fy, w = p.z - fz;
  u = u * u * (3 - 2 * u);
  v = v * v * (3 - 2 * v);
  w = w * w * (3 - 2 * w);
  auto at = [&](int dx, int dy, int dz) {
    return static_cast<double>(coord_hash(x + dx, y + dy, z + dz, seed) >> 11) /
               4503599627370496.0 -
           1.0;
  };
  auto lerp = [](double a, double b, double t) { return a + (b - a) * t; };
  return lerp(lerp(lerp(at(0, 0, 0), at(1, 0, 0), u), lerp(at(0, 1, 0), at(1, 1, 0), u), v),
              lerp(lerp(at(0, 0, 1), at(1, 0, 1), u), lerp(at(0, 1, 1), at(1, 1, 1), u), v), w);
}

void flat_triangles(Vec3 half, std::span<const HalfPlane> bounds, const Affine& local_to_out,
                    Triangles* out);

// The terminal's surface as triangles in its own frame.
void terminal_triangles(const Node& n, const Affine& local_to_out, Triangles* out) {
  if (n.terminal == TerminalKind::FaceArray) {
    for (size_t i = 0; i < n.faces.size(); ++i) {
      Face f = n.faces[i];
      flat_triangles({f.hu, f.hv, 0}, f.bounds, compose(local_to_out, *f.to_face.inverse()), out);
    }
    return;
  }
  int k = flat_axis(n.half);
  if (k < 0) {  // a point-box: its six faces
    Vec3 h = n.half;
    auto corner = [&](int i) {
      return local_to_out.point({i & 1 ? h.x : -h.x, i & 2 ? h.y : -h.y, i & 4 ? h.z : -h.z});
    };
    const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                             {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (const auto& q : faces) {
      add_triangle(out, corner(q[0]), corner(q[1]), corner(q[2]));
      add_triangle(out, corner(q[0]), corner(q[2]), corner(q[3]));
    }
    return;
  }
  flat_triangles(n.half, n.bounds, local_to_out, out);
}

// A flat box cut by its bounds as triangles.
void flat_triangles(Vec3 half, std::span<const HalfPlane> bounds, const Affine& local_to_out,
                    Triangles* out) {
  int k = flat_axis(half);
  int ku = (k + 1) % 3, kv = (k + 2) % 3;
  // The rectangle clipped by each extra bound (Sutherland–Hodgman).
  std::vector<std::array<double, 2>> poly = {
      {-half[ku], -half[kv]}, {half[ku], -half[kv]}, {half[ku], half[kv]}, {-half[ku], half[kv]}};
  for (const HalfPlane& hp : bounds) {
    std::vector<std::array<double, 2>> next;
    for (size_t i = 0; i < poly.size(); ++i) {
      auto a = poly[i], b = poly[(i + 1) % poly.size()];
      double sa = hp.a * a[0] + hp.b * a[1] - hp.c, sb = hp.a * b[0] + hp.b * b[1] - hp.c;
      if (sa <= 0) next.push_back(a);
      if ((sa < 0) != (sb < 0) && sa != sb) {
        double t = sa / (sa - sb);
        next.push_back({a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t});
      }
    }
    poly = std::move(next);
  }
  std::vector<Vec3> pts;
  for (auto q : poly) {
    Vec3 p;
    p[ku] = q[0];
    p[kv] = q[1];
    pts.push_back(local_to_out.point(p));
  }
  for (size_t i = 1; i + 1 < pts.size(); ++i) add_triangle(out, pts[0], pts[i], pts[i + 1]);
}

struct Cutter {
  NodeSource& nodes;
  uint64_t max_terminals;
  Instanced out;
  std::unordered_map<NodeId, uint64_t> terminals, uses;
  std::unordered_map<NodeId, uint32_t> prototype;
  std::vector<NodeId> order;  // parents before children

  uint64_t count(NodeId id) {
    if (auto it = terminals.find(id); it != terminals.end()) return it->second;
    NodePtr n = nodes.get(id);
    uint64_t c = n->kind == NodeKind::Terminal ? 1 : 0;
    for (const Edge& e : n->children) c = std::min<uint64_t>(c + count(e.child), 1ull << 60);
    terminals[id] = c;
    return c;
  }
  void topo(NodeId id, std::unordered_map<NodeId, char>& seen) {
    if (seen[id]) return;
    seen[id] = 1;
    for (const Edge& e : nodes.get(id)->children) topo(e.child, seen);
    order.push_back(id);
  }
  // Unfolds node `id` into `t`, in the frame `local_to_out` maps from.
  void flatten(NodeId id, const Affine& local_to_out, Triangles* t) {
    NodePtr n = nodes.get(id);
    if (n->kind == NodeKind::Terminal) return terminal_triangles(*n, local_to_out, t);
    for (const Edge& e : n->children)
      flatten(e.child, compose(local_to_out, *e.to_child.inverse()), t);
  }
  void walk(NodeId id, const Affine& local_to_world) {
    NodePtr n = nodes.get(id);
    if (n->kind == NodeKind::Interior && uses[id] > 1 && count(id) <= max_terminals) {
      auto [it, fresh] = prototype.try_emplace(id, static_cast<uint32_t>(out.prototypes.size()));
      if (fresh) {
        out.prototypes.emplace_back();
        flatten(id, Affine::identity(), &out.prototypes.back());
      }
      out.instances.push_back({it->second, local_to_world});
      return;
    }
    if (n->kind == NodeKind::Terminal) return terminal_triangles(*n, local_to_world, &out.loose);
    for (const Edge& e : n->children) walk(e.child, compose(local_to_world, *e.to_child.inverse()));
  }
};

}  // namespace

Triangles asteroid(int levels, uint64_t seed) {
  Triangles m = icosphere(levels);
  for (Vec3& p : m.v) {
    double r = 1, amp = 0.18, freq = 1.5;
    for (int o = 0; o < 8; ++o, amp *= 0.5, freq *= 2)
      r += amp * noise(p * freq, seed + static_cast<uint64_t>(o));
    p = p * r;
  }
  return m;
}

MeshFile as_mesh_file(const Triangles& t) {
  MeshFile file;
  Mesh m;
  m.name = "triangles";
  m.positions = t.v;
  for (auto f : t.f) {
    m.face_sizes.push_back(3);
    m.corners.insert(m.corners.end(), f.begin(), f.end());
    m.corner_normals.insert(m.corner_normals.end(), 3, kNoIndex);
    m.face_materials.push_back(kNoIndex);
  }
  file.meshes.push_back(std::move(m));
  file.nodes.push_back({"", Affine::identity(), 0, {}});
  file.roots.push_back(0);
  return file;
}

Triangles unfold(const Scene& scene) {
  Triangles out;
  for (const TerminalInstance& ti : terminal_instances(scene, size_t{1} << 26))
    terminal_triangles(*ti.node, *ti.world_to_local.inverse(), &out);
  return out;
}

Instanced cut_instances(const Scene& scene, uint64_t max_terminals) {
  Cutter c{*scene.nodes, max_terminals, {}, {}, {}, {}, {}};
  std::unordered_map<NodeId, char> seen;
  c.topo(scene.root.child, seen);
  // How often each node appears in the unfolded tree: parents first.
  c.uses[scene.root.child] = 1;
  for (auto it = c.order.rbegin(); it != c.order.rend(); ++it)
    for (const Edge& e : scene.nodes->get(*it)->children) c.uses[e.child] += c.uses[*it];
  c.walk(scene.root.child, *scene.root.to_child.inverse());
  return std::move(c.out);
}

}  // namespace boxwood::race

#include "core/trace.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/terminal.h"
#include "core/vdb_fog.h"
#include "core/vdb_leaf.h"

namespace boxwood {

const char* ray_type_name(RayType t) {
  static const char* names[kRayTypes] = {"primary", "shadow", "reflection", "refraction"};
  return names[static_cast<int>(t)];
}

void TraceCounters::add(const TraceCounters& o) {
  for (int i = 0; i < kRayTypes; ++i) {
    rays[i] += o.rays[i];
    box_tests[i] += o.box_tests[i];
    nodes_visited[i] += o.nodes_visited[i];
  }
  clipped += o.clipped;
  max_depth = std::max(max_depth, o.max_depth);
}

uint64_t TraceCounters::total_box_tests() const {
  uint64_t s = 0;
  for (uint64_t v : box_tests) s += v;
  return s;
}

uint64_t TraceCounters::total_nodes_visited() const {
  uint64_t s = 0;
  for (uint64_t v : nodes_visited) s += v;
  return s;
}

uint64_t extend_path(uint64_t path, uint64_t edge) {
  uint64_t z = path + 0x9E3779B97F4A7C15ull * (edge + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// One link per level from the root: the map into this node's frame.
struct Tracer::Frame {
  const Affine* map;
  const Frame* parent;
  uint64_t path;

  // Carries a normal from this frame to the world: n_w = L₁ᵀ…Lₙᵀ n.
  Vec3 normal_to_world(Vec3 n) const {
    for (const Frame* f = this; f; f = f->parent) n = f->map->transpose_vector(n);
    return normalize(n);
  }
};

struct Tracer::Search {
  RayType type;
  bool nearest;  // nearest hit, or transmittance
  double tmin, tmax;
  Footprint fp;
  uint64_t exclude;
  std::vector<VolumeStep>* volume;
  Hit best;
  double transmit = 1;
  bool done = false;
};

void Tracer::search(Search& s, const Ray& world) {
  counters_.rays[static_cast<int>(s.type)]++;
  scratch_.clear();
  Ray r = transform(scene_.root.to_child, world);
  Interval iv;
  counters_.box_tests[static_cast<int>(s.type)]++;
  if (!slab_test(scene_.root.child_half, r, s.tmin, s.tmax, &iv)) return;
  NodePtr root = scene_.nodes->get(scene_.root.child);
  Frame f{&scene_.root.to_child, nullptr, kRootPath};
  visit(s, *root, r, f, 0);
}

Hit Tracer::nearest(RayType type, const Ray& world, double tmin, double tmax, const Footprint& fp,
                    uint64_t exclude, std::vector<VolumeStep>* volume) {
  Search s{type, true, tmin, tmax, fp, exclude, volume, {}};
  search(s, world);
  return s.best;
}

double Tracer::transmittance(RayType type, const Ray& world, double tmin, double tmax,
                             const Footprint& fp, uint64_t exclude) {
  Search s{type, false, tmin, tmax, {fp.width0, fp.spread, 0, fp.tol_px}, exclude, nullptr, {}};
  search(s, world);
  return s.transmit;
}

void Tracer::record_surface(Search& s, double t, const Frame& f, int depth, const Node& n,
                            Vec3 normal_local, Vec3 geom_local, double uncertainty) {
  if (t >= s.best.t) return;
  s.best.t = t;
  s.tmax = t;
  s.best.normal = f.normal_to_world(normal_local);
  s.best.geom_normal = f.normal_to_world(geom_local);
  s.best.material = n.material;
  s.best.surface = f.path;
  s.best.depth = depth;
  s.best.summary = false;
  s.best.uncertainty = uncertainty;
}

void Tracer::attenuate(Search& s, const Node& n) {
  double kt = n.material < scene_.materials.size() ? scene_.materials[n.material].transmit : 0.0;
  s.transmit *= kt;
  if (s.transmit == 0.0) s.done = true;
}

void Tracer::record_summary(Search& s, double t, const Frame& f, int depth, const Summary& sum,
                            double size) {
  counters_.clipped++;
  if (t >= s.best.t) return;
  s.best.t = t;
  s.tmax = t;
  s.best.normal = f.normal_to_world(sum.normal);
  s.best.geom_normal = s.best.normal;
  s.best.surface = f.path;
  s.best.depth = depth;
  s.best.summary = true;
  s.best.albedo = sum.albedo;
  s.best.coverage = sum.coverage;
  s.best.uncertainty = size;
}

bool Tracer::gather(Search& s, const Node& node, const Ray& r, size_t* begin) {
  *begin = scratch_.size();
  counters_.box_tests[static_cast<int>(s.type)] += node.edges.size();
  gather_children(node.edges, r, s.tmin, s.tmax, scratch_);
  if (s.nearest) {
    std::sort(scratch_.begin() + static_cast<std::ptrdiff_t>(*begin), scratch_.end(),
              [](const Candidate& a, const Candidate& b) {
                return a.t0 < b.t0 || (a.t0 == b.t0 && a.edge < b.edge);
              });
  }
  return scratch_.size() > *begin;
}

// A medium is no surface: a shadow ray is attenuated through it, a nearest
// search records its steps (up to the nearest surface found so far; the
// shader drops those behind the final one).
void Tracer::visit_medium(Search& s, const Node& node, const Ray& r) {
  if (!volumes_ || (s.nearest && !s.volume)) return;
  double ext =
      node.material < scene_.materials.size() ? scene_.materials[node.material].extinction : 0.0;
  if (ext <= 0) return;
  if (s.nearest) {
    march_fog(node, r, s.tmin, s.tmax, [&](double t, double dl) {
      s.volume->push_back({t, ext * dl, node.material});
    });
    return;
  }
  double depth = 0;
  march_fog(node, r, s.tmin, s.tmax, [&](double, double dl) { depth += ext * dl; });
  s.transmit *= std::exp(-depth);
}

void Tracer::visit(Search& s, const Node& node, const Ray& r, const Frame& f, int depth) {
  counters_.nodes_visited[static_cast<int>(s.type)]++;
  counters_.max_depth = std::max(counters_.max_depth, depth);
  if (depth > kMaxDepth)
    throw std::runtime_error("hierarchy deeper than " + std::to_string(kMaxDepth) +
                             " levels (a cycle?)");
  if (node.kind == NodeKind::Terminal) {
    if (is_fog_brick(node)) return visit_medium(s, node, r);
    TerminalHit h;
    if (intersect_terminal(node, r, s.tmin, s.tmax, f.path, s.exclude, &h)) {
      if (!s.nearest) return attenuate(s, node);
      if (h.t >= s.best.t) return;
      // Normals only for a hit that improves the best: a voxel cell's is a
      // trilinear gradient.
      Vec3 normal = surface_normal(node, r, h);
      record_surface(s, h.t, f, depth, node, normal, geometric_normal(node, normal),
                     terminal_uncertainty(node, r, h));
      s.best.surface = terminal_surface(node, f.path, h.part);
    }
    return;
  }
  if (node.kind == NodeKind::Deferred)
    throw std::runtime_error("a deferred node was reached without its expansion");

  size_t begin;
  if (!gather(s, node, r, &begin)) return;
  for (size_t i = begin; i < scratch_.size() && !s.done; ++i) {
    Candidate c = scratch_[i];  // a copy: children push onto scratch_
    if (c.t0 > s.tmax) {
      if (s.nearest) break;  // sorted: the rest are farther still
      continue;
    }
    const Edge& e = node.edges[c.edge];
    Frame cf{&e.to_child, &f, extend_path(f.path, c.edge)};
    // The child's size along the ray, against one pixel's footprint where the
    // ray enters it (both in world units).
    double size = 2 * length(e.child_half) / length(c.ray.d);
    double footprint = s.fp.width0 + s.fp.spread * std::max(c.t0, 0.0);
    if (s.nearest && s.fp.lod_px > 0 && c.t0 > 0 && size < s.fp.lod_px * footprint) {
      record_summary(s, std::max(c.t0, s.tmin), cf, depth + 1, e.child_summary, size);
      continue;
    }
    const Node* child;
    NodePtr hold;
    if (node.inline_children.empty()) {
      hold = scene_.nodes->get(e.child);
      child = hold.get();
    } else {
      child = &node.inline_children[c.edge];
    }
    if (child->kind == NodeKind::Deferred) {
      // Small enough: the expansion's surface is within tolerance of this box,
      // so the box is the point-box the paper's subdivision ends at.
      if (s.fp.tol_px > 0 && size < s.fp.tol_px * footprint) {
        if (cf.path != s.exclude && c.t0 > s.tmin) {
          if (s.nearest) {
            record_surface(s, c.t0, cf, depth + 1, *child, child->summary.normal,
                           child->summary.normal, size);
          } else {
            attenuate(s, *child);
          }
        }
        continue;
      }
      hold = scene_.nodes->expand(e.child, *child);
      child = hold.get();
    }
    visit(s, *child, c.ray, cf, depth + 1);
  }
  scratch_.resize(begin);
}

}  // namespace boxwood

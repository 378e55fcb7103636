// Bicubic patches expanded lazily: agreement with a dense
// tessellation of the same patches, no cracks at seams, expansions only where
// rays pierce, and clear errors for malformed .bpt files.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <set>

#include "core/camera.h"
#include "core/expander.h"
#include "core/patch_piece.h"
#include "core/render.h"
#include "core/trace.h"
#include "scenes/bpt.h"
#include "scenes/scene_json.h"
#include "scenes/teapot_data.h"
#include "store/working_set.h"

namespace boxwood {
namespace {

Scene teapot_only() {
  return load_scene_text(R"({
    "definitions": {"teapot": {"type": "bezier", "file": "builtin:teapot"}},
    "root": [{"ref": "teapot"}],
    "views": {
      "default": {"eye": [2.5, -9, 5], "look": [0.2, 0, 1.4], "fov": 40},
      "spout": {"eye": [6.5, -3, 2.6], "look": [2.9, 0, 2.0], "fov": 14},
      "seams": {"eye": [0.3, -7, 1.2], "look": [0.3, 0, 1.2], "fov": 30}
    }})",
                         "teapot-test", ".");
}

const View& view(const Scene& s, const std::string& name) {
  for (const View& v : s.views)
    if (v.name == name) return v;
  throw std::runtime_error("no view " + name);
}

// The reference: every patch tessellated into n×n quads of two triangles,
// intersected directly (Möller–Trumbore, in double).
struct Tessellation {
  struct Tri {
    Vec3 a, b, c;
    Vec3 na, nb, nc;  // analytic normals at the vertices
  };
  struct PatchTris {
    Vec3 lo, hi;
    std::vector<Tri> tris;
  };
  std::vector<PatchTris> patches;

  Tessellation(const std::vector<BezierPatch>& ps, int n) {
    for (const BezierPatch& b : ps) {
      PatchTris pt{{kInfinity, kInfinity, kInfinity}, {-kInfinity, -kInfinity, -kInfinity}, {}};
      auto P = [&](int i, int j) { return evaluate(b, double(i) / n, double(j) / n); };
      auto N = [&](int i, int j) { return patch_normal(b, double(i) / n, double(j) / n); };
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          pt.tris.push_back(
              {P(i, j), P(i + 1, j), P(i + 1, j + 1), N(i, j), N(i + 1, j), N(i + 1, j + 1)});
          pt.tris.push_back(
              {P(i, j), P(i + 1, j + 1), P(i, j + 1), N(i, j), N(i + 1, j + 1), N(i, j + 1)});
        }
      for (const Tri& t : pt.tris)
        for (Vec3 p : {t.a, t.b, t.c}) pt.lo = vmin(pt.lo, p), pt.hi = vmax(pt.hi, p);
      patches.push_back(std::move(pt));
    }
  }

  bool hit(const Ray& r, double* t_out, Vec3* n_out) const {
    double best = kInfinity;
    for (const PatchTris& p : patches) {
      Interval iv;
      Vec3 c = (p.lo + p.hi) / 2, h = (p.hi - p.lo) / 2 + Vec3{1e-9, 1e-9, 1e-9};
      if (!slab_test(h, {r.o - c, r.d}, 0, best, &iv)) continue;
      for (const Tri& t : p.tris) {
        Vec3 e1 = t.b - t.a, e2 = t.c - t.a, pv = cross(r.d, e2);
        double det = dot(e1, pv);
        if (std::fabs(det) < 1e-300) continue;
        Vec3 tv = r.o - t.a;
        double u = dot(tv, pv) / det;
        if (u < 0 || u > 1) continue;
        Vec3 qv = cross(tv, e1);
        double v = dot(r.d, qv) / det;
        if (v < 0 || u + v > 1) continue;
        double tt = dot(e2, qv) / det;
        if (tt > 1e-9 && tt < best) {
          best = tt;
          *n_out = normalize(t.na * (1 - u - v) + t.nb * u + t.nc * v);
        }
      }
    }
    *t_out = best;
    return best < kInfinity;
  }
};

struct Masks {
  int w, h;
  std::vector<uint8_t> box, ref;
  std::vector<double> angle_deg;  // where both hit
};

Masks compare(const Scene& s, const View& v, int w, int h, double tol) {
  Tessellation tess(parse_bpt(kTeapotBpt, "teapot"), 24);
  Camera cam = Camera::from_view(v, w, h);
  TraceCounters counters;
  Tracer tracer(s, counters);
  Masks m{w, h, std::vector<uint8_t>(w * h), std::vector<uint8_t>(w * h), {}};
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      Ray r = cam.ray(i + 0.5, j + 0.5);
      Hit hb = tracer.nearest(RayType::Primary, r, 0, kInfinity,
                              Footprint{0, cam.pixel_spread(), 0, tol});
      double tr;
      Vec3 nr;
      bool href = tess.hit(r, &tr, &nr);
      m.box[j * w + i] = hb.found();
      m.ref[j * w + i] = href;
      if (hb.found() && href) {
        double c = std::fabs(dot(normalize(hb.normal), nr));  // two-sided
        m.angle_deg.push_back(std::acos(std::min(1.0, c)) * 180 / std::numbers::pi);
      }
    }
  return m;
}

TEST(Patches, TeapotAgreesWithADenseTessellation) {
  Scene s = teapot_only();
  Masks m = compare(s, view(s, "default"), 160, 120, 0.5);
  int both = 0, either = 0;
  for (size_t k = 0; k < m.box.size(); ++k) {
    both += m.box[k] && m.ref[k];
    either += m.box[k] || m.ref[k];
  }
  ASSERT_GT(either, 2000);
  double agree = double(both) / either;
  EXPECT_GE(agree, 0.99) << "coverage agreement over the union of the silhouettes";
  std::sort(m.angle_deg.begin(), m.angle_deg.end());
  double p95 = m.angle_deg[m.angle_deg.size() * 95 / 100];
  double median = m.angle_deg[m.angle_deg.size() / 2];
  EXPECT_LT(median, 2.0);
  EXPECT_LT(p95, 5.0);
}

TEST(Patches, NoCracksAtSeams) {
  // Straight at the body's seams, at a resolution where neighbouring
  // sub-patches stop at different depths: every pixel inside the reference
  // silhouette (all 8 neighbours inside too) must be hit.
  Scene s = teapot_only();
  Masks m = compare(s, view(s, "seams"), 200, 150, 0.5);
  int interior = 0, cracks = 0;
  for (int j = 1; j + 1 < m.h; ++j)
    for (int i = 1; i + 1 < m.w; ++i) {
      bool inside = true;
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) inside = inside && m.ref[(j + dj) * m.w + i + di];
      if (!inside) continue;
      ++interior;
      cracks += !m.box[j * m.w + i];
    }
  ASSERT_GT(interior, 5000);
  EXPECT_EQ(cracks, 0);
}

// Records which deferred nodes a render expands.
class RecordingSource final : public NodeSource {
 public:
  explicit RecordingSource(std::shared_ptr<NodeSource> inner) : inner_(std::move(inner)) {}
  NodePtr get(NodeId id) override { return inner_->get(id); }
  NodePtr expand(NodeId id, const Node& d) override {
    expanded.insert(id);
    return inner_->expand(id, d);
  }
  std::set<NodeId> expanded;

 private:
  std::shared_ptr<NodeSource> inner_;
};

TEST(Patches, ExpandsOnlyPatchesTheRaysPierce) {
  Scene s = teapot_only();
  auto rec = std::make_shared<RecordingSource>(s.nodes);
  s.nodes = rec;
  // The patches, wherever the set's hierarchy of boxes put them, each with
  // the map from the world into its frame.
  struct PatchEdge {
    Edge e;
    Affine world_to_patch;
  };
  std::vector<PatchEdge> patches;
  std::function<void(NodeId, const Affine&)> walk = [&](NodeId id, const Affine& to_node) {
    NodePtr n = s.nodes->get(id);
    for (const Edge& e : n->children) {
      Affine to_child = compose(e.to_child, to_node);
      if (s.nodes->get(e.child)->kind == NodeKind::Deferred)
        patches.push_back({e, to_child});
      else
        walk(e.child, to_child);
    }
  };
  walk(s.root.child, s.root.to_child);
  ASSERT_EQ(patches.size(), 32u);
  const View& v = view(s, "spout");
  const int w = 96, h = 96;
  Camera cam = Camera::from_view(v, w, h);
  TraceCounters counters;
  Tracer tracer(s, counters);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i)
      tracer.nearest(RayType::Primary, cam.ray(i + 0.5, j + 0.5), 0, kInfinity,
                     Footprint{0, cam.pixel_spread(), 0, 0.5});
  // A patch whose box projects entirely outside the image cannot be pierced.
  auto in_view = [&](const PatchEdge& p) {
    const Edge& e = p.e;
    Affine to_world = *p.world_to_patch.inverse();
    double lo_x = kInfinity, hi_x = -kInfinity, lo_y = kInfinity, hi_y = -kInfinity;
    for (int c = 0; c < 8; ++c) {
      Vec3 corner{(c & 1 ? 1 : -1) * e.child_half.x, (c & 2 ? 1 : -1) * e.child_half.y,
                  (c & 4 ? 1 : -1) * e.child_half.z};
      Vec3 d = to_world.point(corner) - cam.eye;
      double z = dot(d, cam.f);
      if (z <= 0) return true;  // behind or around the eye: count it as visible
      double x = dot(d, cam.r) / (z * cam.s), y = dot(d, cam.u) / (z * cam.s * h / w);
      lo_x = std::min(lo_x, x), hi_x = std::max(hi_x, x);
      lo_y = std::min(lo_y, y), hi_y = std::max(hi_y, y);
    }
    return hi_x >= -1 && lo_x <= 1 && hi_y >= -1 && lo_y <= 1;
  };
  int visible = 0, expanded = 0;
  for (const PatchEdge& p : patches) {
    bool vis = in_view(p), exp = rec->expanded.count(p.e.child) > 0;
    visible += vis;
    expanded += exp;
    EXPECT_TRUE(vis || !exp) << "a patch outside the view was expanded";
  }
  // The view holds a corner of the pot: most patches are never touched.
  EXPECT_GT(expanded, 0);
  EXPECT_LE(visible, 16);
  EXPECT_LE(expanded, visible);
}

// The image depends on neither the working set's budget (down to one far
// below the expanded working set, which keeps evicting), nor the thread count,
// nor whether expansions are kept at all; keeping them saves expansions.
TEST(Patches, SameImageWhateverTheBudgetThreadsOrKeeping) {
  Scene base = teapot_only();
  RenderSettings rs;
  rs.width = 96;
  rs.height = 72;
  auto render_with = [&](uint64_t budget, int threads, bool keep, CacheCounters* cache) {
    Scene s = base;
    s.nodes = std::make_shared<WorkingSet>(
        base.nodes, WorkingSetOptions{.budget_bytes = budget, .keep_expansions = keep});
    rs.threads = threads;
    RenderResult r = render(s, view(s, "default"), rs);
    *cache = s.nodes->cache_counters();
    return r.image.rgb;
  };
  CacheCounters whole, tiny, other, discarded;
  auto reference = render_with(0, 1, true, &whole);
  EXPECT_GT(whole.expansions, 100u);
  EXPECT_EQ(whole.evictions, 0u);
  // About two expansions' worth: every new one evicts.
  EXPECT_EQ(render_with(2 << 10, 2, true, &tiny), reference);
  EXPECT_LT(tiny.budget_bytes, whole.peak_bytes / 10);
  EXPECT_GT(tiny.evictions, 0u);
  EXPECT_GT(tiny.expansions, whole.expansions);  // evicted branches are grown again
  EXPECT_EQ(render_with(1 << 20, 8, true, &other), reference);
  EXPECT_EQ(render_with(0, 2, false, &discarded), reference);
  EXPECT_GT(discarded.expansions, 2 * whole.expansions);
  EXPECT_EQ(discarded.resident_bytes, 0u);  // nothing was kept
  EXPECT_GT(whole.expand_ns, 0u);
}

// Every pixel whose ray meets the teapot reaches at least one expansion, and
// the trace says so even where the search served it from the records it holds
// (not through the working set); the trace is the same for any thread count
// and counts every access the working set counts as a hit or a miss.
TEST(Patches, TheAccessTraceRecordsExpansionsTheSearchHolds) {
  Scene base = teapot_only();
  auto traced = [&](int threads, AccessTrace* trace, RenderResult* out) {
    Scene s = base;
    s.nodes = std::make_shared<WorkingSet>(base.nodes, WorkingSetOptions{});
    RenderSettings rs;
    rs.width = 96;
    rs.height = 72;
    rs.threads = threads;
    rs.trace = trace;
    *out = render(s, view(s, "default"), rs);
    return s.nodes->cache_counters();
  };
  AccessTrace one, two;
  RenderResult r1, r2;
  CacheCounters c = traced(1, &one, &r1);
  traced(2, &two, &r2);
  std::vector<BlockAccess> a = one.accesses(), b = two.accesses();
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].time, b[i].time);
    ASSERT_EQ(a[i].block, b[i].block);
    ASSERT_EQ(a[i].repeats, b[i].repeats);
  }
  uint64_t accesses = 0;
  std::set<uint64_t> pixels_with_expansions;
  for (const BlockAccess& x : a) {
    accesses += x.repeats;
    if (x.kind == BlockKind::Expansion) pixels_with_expansions.insert(x.time);
  }
  EXPECT_EQ(accesses, c.hits + c.misses);
  size_t covered = 0;
  for (float v : r1.coverage) covered += v > 0;
  ASSERT_GT(covered, 1000u);
  EXPECT_GE(pixels_with_expansions.size(), covered);
}

// The flat piece of a sub-patch stands for the surface: aimed at points of
// the surface, rays meet the piece (or, grazing, the surface itself) within
// the piece's deviation of the surface at the hit's own (u, v), near the point
// aimed at, and the normal there is the surface's at the point aimed at.
TEST(Patches, FlatPiecesReproduceTheSurface) {
  auto patches = parse_bpt(kTeapotBpt, "teapot");
  const Vec3 eyes[] = {{6, -9, 5}, {-7, 2, 1}, {0.5, 0.3, 9}, {3, 8, -4}};
  int aimed = 0, grazing = 0, nearer = 0;
  double worst_off_surface = 0, worst_angle = 0;
  for (size_t pi = 0; pi < patches.size(); ++pi) {
    BezierPatch sub = patches[pi];
    double u0 = 0, v0 = 0, w = 1;
    int depth = 0;
    // Pieces as the search stops at them: split until flat to within a
    // tolerance (a hundredth, then a thousandth of the pot's height),
    // down a different quarter at each split.
    for (double tolerance : {0.03, 0.003}) {
      while (depth < 12 && !(bilinear_deviation(sub) < tolerance)) {
        ++depth;
        int q = static_cast<int>((pi + static_cast<size_t>(depth)) % 4);
        sub = quarter(sub, q);
        u0 += w * 0.5 * (q / 2);
        v0 += w * 0.5 * (q % 2);
        w *= 0.5;
      }
      const BezierPatch& whole = patches[pi];
      FlatPiece piece{evaluate(whole, u0, v0),
                      evaluate(whole, u0 + w, v0),
                      evaluate(whole, u0, v0 + w),
                      evaluate(whole, u0 + w, v0 + w),
                      bilinear_deviation(sub),
                      u0,
                      v0,
                      w};
      for (const Vec3& eye : eyes)
        for (double a : {0.1, 0.35, 0.6, 0.9})
          for (double b : {0.05, 0.5, 0.95}) {
            double u = u0 + w * a, v = v0 + w * b;
            Vec3 target = evaluate(whole, u, v);
            Vec3 n = patch_normal(whole, u, v);
            Ray r{eye, target - eye};
            double cos_a = std::fabs(dot(normalize(r.d), n));
            // Nearer the silhouette a ray may cross a piece twice, and Newton
            // (core/patch_piece.h) then sometimes lands on the farther
            // crossing: a known limit, bounded by the silhouette tests.
            if (cos_a < 0.25) continue;
            ++aimed;
            PieceHit h;
            PieceMeet m = intersect_piece(piece, r, 0, kInfinity, &h);
            if (m == PieceMeet::Grazing) {
              ++grazing;
              double precision = 1e-6 * length(r.d);
              ASSERT_TRUE(intersect_surface(whole, piece, h.u, h.v, r, 0, kInfinity, precision, &h))
                  << "patch " << pi << " depth " << depth << " start " << h.u << "," << h.v
                  << " aimed " << (u - u0) / w << "," << (v - v0) / w << " cos " << cos_a;
            } else {
              ASSERT_EQ(m, PieceMeet::Hit) << "patch " << pi << " depth " << depth;
            }
            Vec3 at = r.o + r.d * h.t;
            ASSERT_GE(h.u, u0);
            ASSERT_LE(h.u, u0 + w);
            ASSERT_GE(h.v, v0);
            ASSERT_LE(h.v, v0 + w);
            // On the piece, the surface at the hit's (u, v) is within the
            // deviation (convex hull of the difference's control points).
            double off = length(evaluate(whole, h.u, h.v) - at);
            EXPECT_LE(off, piece.deviation * (1 + 1e-9) + 1e-12);
            worst_off_surface = std::max(worst_off_surface, off / piece.deviation);
            // Unless the ray crossed the surface nearer (where a patch
            // curls or closes up: the hit is then that crossing, within the
            // deviation of the surface as checked), the hit is at the point
            // aimed at to within deviation / cos along the ray, with the
            // surface's normal there.
            double along = piece.deviation / cos_a * (1 + 1e-9) + 1e-12;
            if (h.t * length(r.d) < length(r.d) - along) {
              ++nearer;
              continue;
            }
            EXPECT_LE(length(at - target), along)
                << "patch " << pi << " depth " << depth << " grazing " << (m == PieceMeet::Grazing)
                << " dev " << piece.deviation << " cos " << cos_a << " uv " << h.u << "," << h.v
                << " aimed " << u << "," << v;
            double angle = std::acos(std::min(1.0, dot(patch_normal(whole, h.u, h.v), n))) * 180 /
                           std::numbers::pi;
            worst_angle = std::max(worst_angle, angle);
          }
    }
  }
  EXPECT_GT(aimed, 1000);
  EXPECT_LT(nearer, aimed / 100);
  EXPECT_LT(worst_angle, 3.0);
  std::printf(
      "aimed %d, grazing %d, nearer crossings %d, worst off-surface %.3f of the deviation, worst "
      "angle %.3f deg\n",
      aimed, grazing, nearer, worst_off_surface, worst_angle);
}

// intersect_surface first rules out rays whose distance from the piece's part
// of the surface is certain from the control points alone (patch_piece.cpp):
// rays tangent to the surface at a point of the piece's square, and rays
// passing just beside one, must still be found by Newton started there.
TEST(Patches, GrazingRaysThroughThePieceAreNeverRuledOut) {
  auto patches = parse_bpt(kTeapotBpt, "teapot");
  int tried = 0;
  for (const BezierPatch& whole : patches)
    for (int q = 0; q < 4; ++q) {
      double u0 = 0.5 * (q / 2), v0 = 0.5 * (q % 2), w = 0.5;
      FlatPiece piece{evaluate(whole, u0, v0),
                      evaluate(whole, u0 + w, v0),
                      evaluate(whole, u0, v0 + w),
                      evaluate(whole, u0 + w, v0 + w),
                      bilinear_deviation(quarter(whole, q)),
                      u0,
                      v0,
                      w};
      for (double a : {0.0, 0.3, 0.7, 1.0})
        for (double b : {0.0, 0.5, 1.0}) {
          SurfacePoint s = evaluate_derivatives(whole, u0 + w * a, v0 + w * b);
          if (!(length(s.du) > 1e-9)) continue;  // a collapsed edge
          Vec3 n = patch_normal(whole, u0 + w * a, v0 + w * b), t = normalize(s.du);
          for (double lean : {0.0, 1e-3, 0.05}) {
            Vec3 d = normalize(t + n * lean);
            double precision = 1e-6;
            // Through the point, and beside it by half the precision.
            for (double off : {0.0, 0.5 * precision}) {
              Ray r{s.p - d * 3 + cross(d, n) * off, d};
              PieceHit h;
              ++tried;
              ASSERT_TRUE(intersect_surface(whole, piece, a, b, r, 0, kInfinity, precision, &h))
                  << "quarter " << q << " at " << a << "," << b << " lean " << lean;
            }
          }
        }
    }
  EXPECT_GT(tried, 2000);
}

TEST(Bpt, MalformedFilesNameTheLine) {
  auto error_of = [](const std::string& text) {
    try {
      parse_bpt(text, "bad.bpt");
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  std::string patch = "3 3\n";
  for (int k = 0; k < 16; ++k) patch += "0 0 " + std::to_string(k) + "\n";
  EXPECT_NE(error_of("1\n" + patch).find("no error"), std::string::npos);
  EXPECT_NE(error_of("2\n" + patch).find("bad.bpt:19: unexpected end of file"), std::string::npos);
  EXPECT_NE(error_of("1\n3 3\n0 0 x\n").find("bad.bpt:3: 'x' is not a number"), std::string::npos);
  EXPECT_NE(error_of("1\n3 3\n0 0\n").find("bad.bpt:3: expected a control point"),
            std::string::npos);
  EXPECT_NE(error_of("1\n2 2\n").find("bad.bpt:2: only bicubic"), std::string::npos);
  EXPECT_NE(error_of("one\n").find("bad.bpt:1:"), std::string::npos);
  EXPECT_NE(error_of("0\n").find("bad.bpt:1: the number of patches"), std::string::npos);
  EXPECT_NE(error_of("1\n" + patch + "junk\n").find("bad.bpt:19: unexpected text"),
            std::string::npos);
  EXPECT_NE(error_of("1\n3 3\n0 0 1e999\n").find("bad.bpt:3:"), std::string::npos);
}

TEST(Patches, SplitHalvesReproduceTheSurface) {
  auto patches = parse_bpt(kTeapotBpt, "teapot");
  ASSERT_EQ(patches.size(), 32u);
  for (const BezierPatch& b : patches) {
    auto q = split4(b);
    for (double u : {0.1, 0.37, 0.8})
      for (double v : {0.05, 0.5, 0.93}) {
        // (u, v) of the whole patch in the sub-patch that contains it.
        int iu = u >= 0.5, iv = v >= 0.5;
        Vec3 p = evaluate(q[2 * iu + iv], 2 * u - iu, 2 * v - iv);
        EXPECT_LT(length(p - evaluate(b, u, v)), 1e-12);
      }
    OrientedBox box = fit_box(b);
    for (double u = 0; u <= 1; u += 0.125)
      for (double v = 0; v <= 1; v += 0.125) {
        Vec3 p = box.to_frame.point(evaluate(b, u, v));
        for (int a = 0; a < 3; ++a) EXPECT_LE(std::fabs(p[a]), box.half[a] + 1e-12);
      }
  }
}

}  // namespace
}  // namespace boxwood

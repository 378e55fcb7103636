// The race against Embree: the same triangles, the same camera and
// resolution, primary rays only, on 1 and 2 threads, side by side in one run.
// A large single mesh (a generated asteroid), and an instanced scene (the
// city): Boxwood's own graph of it, Boxwood's import of its unfolded
// triangles, and Embree's flat and two-level instanced versions of them.
#include <malloc.h>
#include <sys/resource.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <numbers>

#include "bench/race_embree.h"
#include "core/graph_stats.h"
#include "core/trace.h"
#include "scenes/auto_hierarchy.h"
#include "scenes/builtin.h"
#include "scenes/mesh_build.h"
#include "scenes/mesh_obj.h"

namespace boxwood::race {
namespace {

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Processor time of the whole process (all threads), seconds: on a shared
// machine it measures the work where wall time measures the neighbours too.
double cpu_seconds() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  auto s = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_usec) * 1e-6;
  };
  return s(ru.ru_utime) + s(ru.ru_stime);
}

struct Contender {
  std::string engine;
  double build_s = 0;
  double bytes = 0;
  uint64_t triangles = 0;  // what the engine was given, instanced
  const Scene* boxwood = nullptr;
  const EmbreeScene* embree = nullptr;
};

// Boxwood's nearest hit for each pixel's centre ray, by 32×32 tiles.
double render_boxwood(const Scene& s, const Camera& cam, int w, int h, int threads,
                      std::vector<float>* t, TraceCounters* total) {
  t->assign(static_cast<size_t>(w) * h, std::numeric_limits<float>::infinity());
  const int tiles_x = (w + 31) / 32, tiles = tiles_x * ((h + 31) / 32);
  std::vector<TraceCounters> counters(static_cast<size_t>(tiles));
  auto t0 = std::chrono::steady_clock::now();
  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_for(0, tiles, [&](int tile) {
      Tracer tracer(s, counters[static_cast<size_t>(tile)]);
      int x0 = (tile % tiles_x) * 32, y0 = (tile / tiles_x) * 32;
      for (int y = y0; y < std::min(y0 + 32, h); ++y)
        for (int x = x0; x < std::min(x0 + 32, w); ++x) {
          Hit hit = tracer.nearest(RayType::Primary, cam.ray(x + 0.5, y + 0.5), 0, kInfinity, {});
          if (hit.found()) (*t)[static_cast<size_t>(y) * w + x] = static_cast<float>(hit.t);
        }
    });
  });
  double secs = since(t0);
  *total = {};
  for (const TraceCounters& c : counters) total->add(c);
  return secs;
}

Scene scene_of(std::shared_ptr<MemoryGraph> g, const GraphBuilder& b, const Placed& p,
               const std::string& name) {
  Scene s;
  s.name = name;
  s.nodes = g;
  s.root = b.root_edge(p.part, p.place);
  s.materials = {Material{}};
  s.counts = count_nodes(*g, s.root.child);
  return s;
}

// Boxwood's import of a triangle soup: hierarchy, and sharing if asked.
Scene import(const Triangles& tri, const HierarchyOptions& h, double* build_s, MeshStats* st) {
  auto g = std::make_shared<MemoryGraph>();
  static const std::vector<Material> mats{Material{}};
  GraphBuilder b(*g, mats);
  MeshOptions o;
  o.hierarchy = h;
  auto t0 = std::chrono::steady_clock::now();
  Placed p = build_mesh(*g, b, as_mesh_file(tri), {}, 0, o, st, "triangles");
  *build_s = since(t0);
  return scene_of(g, b, p, "import");
}

double agreement(const std::vector<float>& a, const std::vector<float>& b) {
  size_t same = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    bool ha = a[i] < std::numeric_limits<float>::infinity(),
         hb = b[i] < std::numeric_limits<float>::infinity();
    if (ha == hb && (!ha || std::fabs(a[i] - b[i]) <= 1e-3f * std::max(a[i], b[i]))) ++same;
  }
  return 100.0 * static_cast<double>(same) / static_cast<double>(a.size());
}

// Every contender renders the view on each thread count; the first one
// (Embree flat) is the yardstick for speed and for the picture's agreement.
void race(const std::string& title, const View& view, std::vector<Contender>& cs, int w, int h,
          const std::vector<int>& threads, int repeats) {
  Camera cam = Camera::from_view(view, w, h);
  std::printf("\n### %s\n\n", title.c_str());
  std::printf("%dx%d primary rays, best of %d; view eye (%g, %g, %g) look (%g, %g, %g) fov %g\n\n",
              w, h, repeats, view.eye.x, view.eye.y, view.eye.z, view.look.x, view.look.y,
              view.look.z, view.fov);
  std::printf(
      "| engine | triangles | build s | memory MB | threads | Mrays/s | ratio | "
      "Mrays/CPU-s | ratio | hit pixels | agree %% | box tests/ray |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (int th : threads) {
    std::vector<float> reference;
    double ref_mrays = 0, ref_cpu = 0;
    for (const Contender& c : cs) {
      double best = kInfinity, best_cpu = kInfinity;
      std::vector<float> t;
      TraceCounters counters;
      for (int r = 0; r < repeats; ++r) {
        double c0 = cpu_seconds();
        double s = c.embree ? c.embree->render(cam, w, h, th, &t)
                            : render_boxwood(*c.boxwood, cam, w, h, th, &t, &counters);
        best = std::min(best, s);
        best_cpu = std::min(best_cpu, cpu_seconds() - c0);
      }
      double rays = static_cast<double>(w) * h;
      double mrays = rays / best / 1e6, cpu = rays / best_cpu / 1e6;
      if (reference.empty()) {
        reference = t;
        ref_mrays = mrays;
        ref_cpu = cpu;
      }
      size_t hits = 0;
      for (float v : t) hits += v < std::numeric_limits<float>::infinity();
      char tests[32] = "-";
      if (c.boxwood)
        std::snprintf(tests, sizeof tests, "%.1f",
                      static_cast<double>(counters.box_tests[0]) / rays);
      std::printf(
          "| %s | %llu | %.2f | %.1f | %d | %.2f | %.3f | %.2f | %.3f | %zu | %.3f | %s |\n",
          c.engine.c_str(), static_cast<unsigned long long>(c.triangles), c.build_s,
          c.bytes / 1048576.0, th, mrays, mrays / ref_mrays, cpu, cpu / ref_cpu, hits,
          agreement(reference, t), tests);
      std::fflush(stdout);
    }
  }
}

// The cost model's box tests per ray, for lines through the root box and for
// lines through a sphere about `centre` holding every root compared (radius
// `radius`): only the second compares hierarchies whose roots differ.
void cost_line(const std::string& what, const Scene& s, Vec3 centre, double radius) {
  std::printf(
      "- %s: expected box tests per ray (cost model) %.1f through the root box, "
      "%.2f through the sphere of radius %.3g about (%.3g, %.3g, %.3g)\n",
      what.c_str(), expected_box_tests(*s.nodes, s.root),
      expected_box_tests(*s.nodes, s.root, 4 * std::numbers::pi * radius * radius), radius,
      centre.x, centre.y, centre.z);
}

// The radius of a sphere about `c` that holds the scene's root box.
double holding_radius(const Scene& s, Vec3 c) {
  return length(s.root.to_child.inverse()->point({}) - c) + length(s.root.child_half);
}

// Boxwood alone on the asteroid, one hierarchy option at a time: the cost
// model's box tests per line through one sphere (2·the largest vertex
// distance, holding every root), the box tests primary rays make, the speed.
void sweep(int levels, int w, int h, int repeats) {
  Triangles tri = asteroid(levels, 1);
  double radius = 0;
  for (Vec3 p : tri.v) radius = std::max(radius, 2 * length(p));
  View view{"asteroid", {0.4, -3.6, 1.1}, {0, 0, 0}, {0, 0, 1}, 40};
  Camera cam = Camera::from_view(view, w, h);
  std::printf("\n### Hierarchy options: asteroid, %zu triangles, %dx%d primary rays, 1 thread\n\n",
              tri.f.size(), w, h);
  std::printf(
      "| boxes | branching | build s | memory MB | depth | expected box tests per line "
      "(sphere r = %.2f) | box tests per primary ray | Mrays/CPU-s |\n",
      radius);
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|\n");
  for (bool oriented : {true, false}) {
    for (int branching : {2, 4, 8, 16}) {
      HierarchyOptions o;
      o.oriented = oriented;
      o.branching = branching;
      double build = 0;
      MeshStats st;
      Scene s = import(tri, o, &build, &st);
      double best_cpu = kInfinity;
      std::vector<float> t;
      TraceCounters c;
      for (int r = 0; r < repeats; ++r) {
        double c0 = cpu_seconds();
        render_boxwood(s, cam, w, h, 1, &t, &c);
        best_cpu = std::min(best_cpu, cpu_seconds() - c0);
      }
      double rays = static_cast<double>(w) * h;
      std::printf("| %s | %d | %.2f | %.1f | %d | %.2f | %.1f | %.3f |\n",
                  oriented ? "oriented" : "axis-aligned", branching, build,
                  static_cast<double>(s.counts.bytes) / 1048576.0, s.counts.depth,
                  expected_box_tests(*s.nodes, s.root, 4 * std::numbers::pi * radius * radius),
                  static_cast<double>(c.box_tests[0]) / rays, rays / best_cpu / 1e6);
      std::fflush(stdout);
    }
  }
}

// An OBJ file's faces as world triangles (polygons fanned), as Embree gets them.
Triangles obj_triangles(const std::string& path) {
  MeshFile file = read_obj(path);
  Triangles t;
  for (const Mesh& m : file.meshes) {
    uint32_t base = static_cast<uint32_t>(t.v.size());
    t.v.insert(t.v.end(), m.positions.begin(), m.positions.end());
    size_t c = 0;
    for (uint32_t n : m.face_sizes) {
      for (uint32_t k = 1; k + 1 < n; ++k)
        t.f.push_back({base + m.corners[c], base + m.corners[c + k], base + m.corners[c + k + 1]});
      c += n;
    }
  }
  return t;
}

Vec3 parse_vec3(const std::string& s, const char* what) {
  Vec3 v;
  if (std::sscanf(s.c_str(), "%lf,%lf,%lf", &v.x, &v.y, &v.z) != 3)
    throw std::invalid_argument(std::string(what) + " must be X,Y,Z, got '" + s + "'");
  return v;
}

// One mesh file against Embree flat: the read (shared), each engine's build,
// the race, and the whole process as read + build + one render on 1 thread.
void race_obj(const std::string& path, const View& view, int w, int h,
              const std::vector<int>& threads, int repeats, const HierarchyOptions& ho) {
  auto t0 = std::chrono::steady_clock::now();
  Triangles tri = obj_triangles(path);
  double read_s = since(t0);
  double bw_build = 0;
  MeshStats st;
  Scene bw = import(tri, ho, &bw_build, &st);
  auto em = EmbreeScene::flat(tri);
  uint64_t n = tri.f.size();
  std::vector<Contender> cs{
      {"Embree flat", em->build_s(), static_cast<double>(em->bytes()), n, nullptr, em.get()},
      {"Boxwood", bw_build, static_cast<double>(bw.counts.bytes), n, &bw, nullptr}};
  std::string name = path.substr(path.find_last_of('/') + 1);
  race(name + ", " + std::to_string(n) + " triangles", view, cs, w, h, threads, repeats);
  Camera cam = Camera::from_view(view, w, h);
  std::vector<float> t;
  TraceCounters c;
  // Processor seconds of one-thread renders: on a shared machine they count
  // the work, where wall time counts the neighbours too.
  double em_render = kInfinity, bw_render = kInfinity;
  for (int r = 0; r < repeats; ++r) {
    double c0 = cpu_seconds();
    em->render(cam, w, h, 1, &t);
    em_render = std::min(em_render, cpu_seconds() - c0);
    c0 = cpu_seconds();
    render_boxwood(bw, cam, w, h, 1, &t, &c);
    bw_render = std::min(bw_render, cpu_seconds() - c0);
  }
  double em_whole = read_s + em->build_s() + em_render, bw_whole = read_s + bw_build + bw_render;
  std::printf(
      "\n- %s: read %.3f s; build Embree %.3f s, Boxwood %.3f s (%.2fx); render (1 thread, "
      "alternating, best of %d, CPU s) Embree %.3f s, Boxwood %.3f s (%.2fx); whole process Embree "
      "%.3f s, Boxwood %.3f s (%.2fx); bytes per triangle Embree %.1f, Boxwood %.1f\n",
      name.c_str(), read_s, em->build_s(), bw_build, bw_build / em->build_s(), repeats, em_render,
      bw_render, bw_render / em_render, em_whole, bw_whole, bw_whole / em_whole,
      static_cast<double>(em->bytes()) / static_cast<double>(n),
      static_cast<double>(bw.counts.bytes) / static_cast<double>(n));
}

// Where an imported mesh's bytes go (NodeCounts::bytes split by part), and
// the heap the graph really holds (malloc's bytes in use with the graph alive,
// less those before the import): the difference is the allocator's headers and
// the node vector's spare capacity, which NodeCounts does not count.
void memory_breakdown(const MemoryGraph& g, uint64_t n, double heap) {
  double node = 0, blocks = 0, faces = 0, face_spare = 0, face_rest = 0, other = 0;
  uint64_t arrays = 0, interior = 0;
  for (NodeId id = g.first_id(); id < g.end_id(); ++id) {
    const Node& x = g.node(id);
    node += sizeof(Node);
    arrays += x.faces.empty() ? 0 : 1;
    interior += x.kind == NodeKind::Interior ? 1 : 0;
    blocks += static_cast<double>(x.children.bytes());
    double fb = static_cast<double>(x.faces.block_count() * sizeof(FaceBlock));
    double per = static_cast<double>(sizeof(FaceBlock)) / kFaceLanes;
    faces += per * static_cast<double>(x.faces.size());
    face_spare += fb - per * static_cast<double>(x.faces.size());
    face_rest += static_cast<double>(x.faces.bytes()) - fb;
    other +=
        static_cast<double>(node_bytes(x) - sizeof(Node) - x.children.bytes() - x.faces.bytes());
  }
  double total = node + blocks + faces + face_spare + face_rest + other;
  auto per_tri = [&](double b) { return b / static_cast<double>(n); };
  std::printf(
      "- bytes per triangle: %.1f counted (faces %.1f, spare face lanes %.1f, face arrays' "
      "headers and side lists %.1f, Node records %.1f, child blocks %.1f, other %.1f); heap in "
      "use %.1f (allocator and node-vector slack %.1f); %llu nodes: %llu interior, %llu face "
      "arrays "
      "of %.1f faces on average\n",
      per_tri(total), per_tri(faces), per_tri(face_spare), per_tri(face_rest), per_tri(node),
      per_tri(blocks), per_tri(other), per_tri(heap), per_tri(heap - total),
      static_cast<unsigned long long>(g.size()), static_cast<unsigned long long>(interior),
      static_cast<unsigned long long>(arrays),
      static_cast<double>(n) / static_cast<double>(std::max<uint64_t>(arrays, 1)));
}

// Import time and memory only: each engine builds `repeats` times,
// alternating; the best build of each, and the breakdown of Boxwood's bytes.
void build_race(const std::string& name, const Triangles& tri, const HierarchyOptions& ho,
                int repeats) {
  double best_bw = kInfinity, best_em = kInfinity, em_bytes = 0;
  uint64_t n = tri.f.size();
  for (int r = 0; r < repeats; ++r) {
    auto in_use = [] { return static_cast<double>(mallinfo2().uordblks + mallinfo2().hblkhd); };
    double before = in_use(), s = 0;
    MeshStats st;
    Scene bw = import(tri, ho, &s, &st);
    double heap = in_use() - before;
    best_bw = std::min(best_bw, s);
    if (r == 0) {
      std::printf("\n### %s, %llu triangles\n\n", name.c_str(), static_cast<unsigned long long>(n));
      memory_breakdown(*std::static_pointer_cast<MemoryGraph>(bw.nodes), n, heap);
    }
    bw = Scene{};
    auto em = EmbreeScene::flat(tri);
    best_em = std::min(best_em, em->build_s());
    em_bytes = static_cast<double>(em->bytes());
  }
  std::printf(
      "- build, best of %d alternating (wall s): Embree %.3f, Boxwood %.3f (%.2fx); bytes per "
      "triangle Embree %.1f\n",
      repeats, best_em, best_bw, best_bw / best_em, em_bytes / static_cast<double>(n));
}

int run(int argc, char** argv) {
  CLI::App app{"Boxwood against Embree: primary rays on the same triangles"};
  int levels = 8, city = 2, repeats = 3;
  std::string size = "1024x768";
  std::vector<int> threads{1, 2};
  app.add_option("--levels", levels, "Asteroid subdivisions (20*4^L triangles)")
      ->check(CLI::Range(1, 10));
  app.add_option("--city", city, "City size (4^K districts)")->check(CLI::Range(0, 4));
  app.add_option("--size", size, "Image WxH");
  app.add_option("--threads", threads, "Thread counts")->delimiter(',');
  app.add_option("--repeats", repeats, "Renders per measurement (best is kept)")
      ->check(CLI::Range(1, 20));
  bool only_sweep = false, only_build = false;
  app.add_flag("--sweep", only_sweep, "Only Boxwood's hierarchy options on the asteroid");
  app.add_flag("--build-only", only_build,
               "Only the builds and memory of the asteroid (or --obj): no render");
  std::string obj, eye, look, up = "0,1,0";
  double fov = 40;
  HierarchyOptions ho;
  app.add_option("--leaf", ho.leaf, "The OBJ's hierarchy: faces per leaf")
      ->check(CLI::Range(1, 64));
  bool obj_aligned = false;
  app.add_flag("--axis-aligned", obj_aligned,
               "The OBJ's hierarchy: boxes aligned with the mesh's axes");
  app.add_option("--branching", ho.branching, "The OBJ's hierarchy: children per node")
      ->check(CLI::Range(2, 64));
  app.add_option("--obj", obj, "Only this OBJ file against Embree (with --eye, --look)");
  app.add_option("--eye", eye, "The OBJ's camera position X,Y,Z");
  app.add_option("--look", look, "The OBJ's camera target X,Y,Z");
  app.add_option("--up", up, "The OBJ's camera up X,Y,Z");
  app.add_option("--fov", fov, "The OBJ's camera horizontal field of view, degrees");
  CLI11_PARSE(app, argc, argv);
  ho.oriented = !obj_aligned;
  int w = 0, h = 0;
  if (std::sscanf(size.c_str(), "%dx%d", &w, &h) != 2 || w < 1 || h < 1 || w > 8192 || h > 8192)
    throw std::invalid_argument("--size must be WxH");
  if (only_sweep) {
    sweep(levels, w, h, repeats);
    return 0;
  }
  if (only_build) {
    if (obj.empty())
      build_race("asteroid", asteroid(levels, 1), ho, repeats);
    else
      build_race(obj.substr(obj.find_last_of('/') + 1), obj_triangles(obj), ho, repeats);
    return 0;
  }
  if (!obj.empty()) {
    View v{"obj", parse_vec3(eye, "--eye"), parse_vec3(look, "--look"), parse_vec3(up, "--up"),
           fov};
    race_obj(obj, v, w, h, threads, repeats, ho);
    return 0;
  }

  // The large single mesh.
  {
    Triangles tri = asteroid(levels, 1);
    double bw_build = 0;
    MeshStats st;
    Scene bw = import(tri, {}, &bw_build, &st);
    auto em = EmbreeScene::flat(tri);
    uint64_t n = tri.f.size();
    double aa_build = 0;
    MeshStats aa_st;
    HierarchyOptions aligned;
    aligned.oriented = false;
    Scene aa = import(tri, aligned, &aa_build, &aa_st);
    std::vector<Contender> cs{
        {"Embree flat", em->build_s(), static_cast<double>(em->bytes()), n, nullptr, em.get()},
        {"Boxwood", bw_build, static_cast<double>(bw.counts.bytes), n, &bw, nullptr},
        {"Boxwood, axis-aligned boxes", aa_build, static_cast<double>(aa.counts.bytes), n, &aa,
         nullptr}};
    View v{"asteroid", {0.4, -3.6, 1.1}, {0, 0, 0}, {0, 0, 1}, 40};
    race("Large single mesh: asteroid, " + std::to_string(n) + " triangles", v, cs, w, h, threads,
         repeats);
    std::printf("\n");
    Vec3 c{};
    double r = std::max(holding_radius(bw, c), holding_radius(aa, c));
    cost_line("Boxwood asteroid", bw, c, r);
    cost_line("Boxwood asteroid, axis-aligned boxes", aa, c, r);
    std::printf("- Boxwood asteroid: %llu nodes stored, depth %d\n",
                static_cast<unsigned long long>(bw.counts.stored), bw.counts.depth);
  }

  // The instanced scene.
  {
    auto t0 = std::chrono::steady_clock::now();
    Scene native = load_builtin("city?size=" + std::to_string(city));
    double native_build = since(t0);
    Triangles tri = unfold(native);
    Instanced inst = cut_instances(native, 4096);
    uint64_t n = tri.f.size();
    double imp_build = 0;
    MeshStats st;
    Scene imported = import(tri, {}, &imp_build, &st);
    auto flat = EmbreeScene::flat(tri);
    auto two = EmbreeScene::instanced(inst);
    std::vector<Contender> cs{
        {"Embree flat", flat->build_s(), static_cast<double>(flat->bytes()), n, nullptr,
         flat.get()},
        {"Embree instances", two->build_s(), static_cast<double>(two->bytes()), n, nullptr,
         two.get()},
        {"Boxwood city graph", native_build, static_cast<double>(native.counts.bytes),
         native.counts.terminal_instanced, &native, nullptr},
        {"Boxwood from triangles", imp_build, static_cast<double>(imported.counts.bytes), n,
         &imported, nullptr}};
    View v = native.views.front();
    for (const View& x : native.views)
      if (x.name == (city > 0 ? "overview" : "default")) v = x;
    race("Instanced scene: builtin:city?size=" + std::to_string(city) + ", " + std::to_string(n) +
             " triangles",
         v, cs, w, h, threads, repeats);
    std::printf("\n");
    std::printf(
        "- the city graph has %llu terminal rectangles and polygons (%llu stored); "
        "unfolded they are %llu triangles\n",
        static_cast<unsigned long long>(native.counts.terminal_instanced),
        static_cast<unsigned long long>(native.counts.terminal_stored),
        static_cast<unsigned long long>(n));
    std::printf("- Embree instances: %zu prototypes, %zu instances, %zu loose triangles\n",
                inst.prototypes.size(), inst.instances.size(), inst.loose.f.size());
    std::printf(
        "- Boxwood from triangles: %llu pieces, %llu copies found, %llu nodes merged, "
        "%llu nodes stored\n",
        static_cast<unsigned long long>(st.pieces), static_cast<unsigned long long>(st.copies),
        static_cast<unsigned long long>(st.merged),
        static_cast<unsigned long long>(imported.counts.stored));
    Vec3 lo, hi;
    scene_bounds(native, &lo, &hi);
    Vec3 c = (lo + hi) / 2;
    double r = std::max(holding_radius(native, c), holding_radius(imported, c));
    cost_line("Boxwood city graph", native, c, r);
    cost_line("Boxwood from triangles", imported, c, r);
  }
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  std::printf("- peak resident memory of the whole run: %.0f MB\n",
              static_cast<double>(ru.ru_maxrss) / 1024.0);
  return 0;
}

}  // namespace
}  // namespace boxwood::race

int main(int argc, char** argv) {
  try {
    return boxwood::race::run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "boxwood_mesh_race: error: %s\n", e.what());
    return 1;
  }
}

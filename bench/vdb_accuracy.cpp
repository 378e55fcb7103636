// Error against time for level sets: builtin:vdb's shape at three
// voxel sizes, each hit at the voxel box or refined, against a refined render
// of a grid four times finer than the finest. Primary rays only, one thread,
// a fresh working set per repeat (the leaves' expansion is part of the time).
// Prints a markdown table; --csv writes the points for a plot. --write-vdb
// writes the shape as a .vdb file (for vdb_render and the large-grid bench).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <vector>

#include "core/camera.h"
#include "core/trace.h"
#include "scenes/scene_json.h"
#include "scenes/vdb_import.h"
#include "store/working_set.h"

namespace boxwood {
namespace {

constexpr double kFinest = 0.02;  // builtin:vdb's default voxel size

Scene shape(double voxel, const std::string& accuracy) {
  char text[256];
  std::snprintf(text, sizeof text,
                R"({"definitions": {"s": {"type": "vdb", "file": "builtin:vdb", "voxel": %.6g,
                    "accuracy": "%s"}}, "root": [{"ref": "s"}]})",
                voxel, accuracy.c_str());
  return load_scene_text(text, "bench", ".");
}

struct Trace {
  std::vector<double> t;  // per pixel, kInfinity for a miss
  double seconds = 0;
};

Trace trace_all(const Scene& base, int w, int h, int repeats) {
  View v{"default", {3.2, -5.2, 2.6}, {0, 0, 0}, {0, 0, 1}, 40};
  Camera cam = Camera::from_view(v, w, h);
  Trace out;
  out.seconds = kInfinity;
  for (int rep = 0; rep < std::max(1, repeats); ++rep) {
    Scene s = base;
    s.nodes = std::make_shared<WorkingSet>(base.nodes, WorkingSetOptions{});
    TraceCounters counters;
    Tracer tracer(s, counters);
    std::vector<double> t(static_cast<size_t>(w) * h);
    auto start = std::chrono::steady_clock::now();
    for (int j = 0; j < h; ++j)
      for (int i = 0; i < w; ++i)
        t[static_cast<size_t>(j) * w + i] =
            tracer.nearest(RayType::Primary, cam.ray(i + 0.5, j + 0.5), 0, kInfinity, Footprint{})
                .t;
    double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    out.seconds = std::min(out.seconds, secs);
    out.t = std::move(t);
  }
  return out;
}

int run(int argc, char** argv) {
  CLI::App app{"Level-set error against time: voxel box and refined hits, three voxel sizes"};
  std::string size = "320x240", csv;
  int repeats = 3;
  app.add_option("--size", size, "image size WxH");
  app.add_option("--repeats", repeats, "renders per configuration (the best time is kept)");
  app.add_option("--csv", csv, "also write coarse,accuracy,voxel,seconds,mean_err,p99_err here");
  std::string write_vdb;
  double voxel_size = kFinest;
  app.add_option("--write-vdb", write_vdb,
                 "only write builtin:vdb's level set (grid 'surface') to this .vdb file");
  app.add_option("--voxel", voxel_size, "the voxel size of --write-vdb");
  CLI11_PARSE(app, argc, argv);
  if (!write_vdb.empty()) {
    write_builtin_vdb(write_vdb, voxel_size);
    return 0;
  }
  int w = 0, h = 0;
  if (std::sscanf(size.c_str(), "%dx%d", &w, &h) != 2 || w <= 0 || h <= 0) {
    std::fprintf(stderr, "vdb_accuracy: --size must be WxH\n");
    return 2;
  }
  Trace ref = trace_all(shape(kFinest / 4, "refined"), w, h, 1);
  std::printf(
      "| voxel | hit | time (s) | mean error (voxels) | p99 error (voxels) | max error "
      "(voxels) | coverage differs (%% px) |\n|---|---|---|---|---|---|---|\n");
  std::ofstream out;
  if (!csv.empty()) out.open(csv);
  for (int coarse = 0; coarse <= 2; ++coarse) {
    double voxel = kFinest * (1 << coarse);
    for (const char* acc : {"box", "refined"}) {
      Trace t = trace_all(shape(voxel, acc), w, h, repeats);
      std::vector<double> err;
      int differ = 0;
      for (size_t k = 0; k < t.t.size(); ++k) {
        bool a = t.t[k] < kInfinity, b = ref.t[k] < kInfinity;
        if (a != b) ++differ;
        if (a && b) err.push_back(std::fabs(t.t[k] - ref.t[k]) / kFinest);
      }
      std::sort(err.begin(), err.end());
      double mean = 0;
      for (double e : err) mean += e;
      mean /= static_cast<double>(std::max<size_t>(1, err.size()));
      double p99 = err.empty() ? 0 : err[err.size() * 99 / 100];
      double mx = err.empty() ? 0 : err.back();
      std::printf("| %g (%d×) | %s | %.3f | %.3f | %.3f | %.3f | %.2f |\n", voxel, 1 << coarse, acc,
                  t.seconds, mean, p99, mx, 100.0 * differ / static_cast<double>(t.t.size()));
      if (out)
        out << coarse << ',' << acc << ',' << voxel << ',' << t.seconds << ',' << mean << ',' << p99
            << '\n';
    }
  }
  std::printf(
      "\nErrors are |t − t_ref| along the pixel's ray in units of the finest voxel (%g), "
      "over pixels both hit; the reference is a refined render of a grid of voxel %g.\n",
      kFinest, kFinest / 4);
  return 0;
}

}  // namespace
}  // namespace boxwood

int main(int argc, char** argv) {
  try {
    return boxwood::run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vdb_accuracy: %s\n", e.what());
    return 1;
  }
}

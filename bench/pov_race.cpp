// The race against POV-Ray on the Newell teapot: the same 32 bicubic patches,
// camera, light and shading (bench/teapot_pov.json against
// ../shared/peers/teapot.pov), 1 spp, no anti-aliasing. POV-Ray tessellates
// each patch into 2^u_steps × 2^u_steps flat pieces before tracing; Boxwood
// subdivides lazily down to its --tol flatness. Both are measured against one
// fine reference (Boxwood at --reference-tol): RMSE of the linear images and
// silhouette disagreement, against time, so that the two Pareto fronts can
// be compared. The programs alternate in every repeat; each time is the best
// of the repeats, wall and processor time both (POV-Ray's own "Trace Time"
// and its CPU-seconds; Boxwood's render time and the process's CPU time).
#include <png.h>

#include <CLI/CLI.hpp>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "base/atomic_file.h"
#include "bench/report/ladder.h"
#include "bench/report/plot.h"
#include "bench/report/table.h"
#include "core/render.h"
#include "frontend/render_request.h"
#include "frontend/source.h"

namespace boxwood {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot read");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// What an image shows, as POV-Ray's file has it: 8-bit linear light
// (File_Gamma=1.0, which its PNG declares), and which pixels are covered (the
// background is black; every lit or shadowed surface has ambient light).
struct Shot {
  Image image;
  std::vector<uint8_t> covered;
};

// A PNG as linear light: libpng applies the file's gamma (1.0 for POV-Ray's
// files) and gives 16-bit linear samples, exact for 8-bit linear files.
Shot read_linear_png(const std::string& path) {
  png_image im{};
  im.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&im, path.c_str()))
    throw std::runtime_error(path + ": " + im.message);
  im.format = PNG_FORMAT_LINEAR_RGB;
  std::vector<uint16_t> px(PNG_IMAGE_SIZE(im) / sizeof(uint16_t));
  if (!png_image_finish_read(&im, nullptr, px.data(), 0, nullptr)) {
    png_image_free(&im);
    throw std::runtime_error(path + ": " + im.message);
  }
  Shot s;
  s.image = Image(static_cast<int>(im.width), static_cast<int>(im.height));
  s.covered.resize(static_cast<size_t>(im.width) * im.height);
  for (size_t p = 0; p < s.covered.size(); ++p) {
    float m = 0;
    for (size_t c = 0; c < 3; ++c) {
      float v = static_cast<float>(std::round(px[3 * p + c] / 257.0) / 255.0);
      s.image.rgb[3 * p + c] = v;
      m = std::max(m, v);
    }
    s.covered[p] = m >= 8 / 255.f;
  }
  return s;
}

// Boxwood's image as POV-Ray's file would hold it: 8-bit linear.
Shot quantised(const RenderResult& r) {
  Shot s;
  s.image = r.image;
  for (float& v : s.image.rgb) v = std::round(std::clamp(v, 0.f, 1.f) * 255.f) / 255.f;
  s.covered.resize(r.coverage.size());
  for (size_t p = 0; p < r.coverage.size(); ++p) s.covered[p] = r.coverage[p] >= 0.5f;
  return s;
}

double silhouette_off(const Shot& s, const Shot& ref) {
  size_t covered = 0, off = 0;
  for (size_t p = 0; p < ref.covered.size(); ++p) {
    covered += ref.covered[p];
    off += ref.covered[p] != s.covered[p];
  }
  return covered ? static_cast<double>(off) / static_cast<double>(covered) : 0;
}

struct Timing {
  double wall = kInfinity, cpu = kNaN;
  void keep(double w, double c) {
    if (w < wall) wall = w, cpu = c;
  }
};

struct Povray {
  std::string source;  // the .pov text
  std::string work;
  int size = 1024, threads = 1;

  // Renders at u_steps = v_steps = steps; returns the image and adds the
  // trace time to `t`.
  Shot run(int steps, Timing* t) const {
    std::string text = source;
    const std::string from = "u_steps 4 v_steps 4";
    std::string to = "u_steps " + std::to_string(steps) + " v_steps " + std::to_string(steps);
    size_t n = 0;
    for (size_t i = text.find(from); i != std::string::npos; i = text.find(from, i + to.size())) {
      text.replace(i, from.size(), to);
      ++n;
    }
    if (n == 0) throw std::runtime_error("the .pov scene has no 'u_steps 4 v_steps 4' to edit");
    std::string pov = work + "/teapot_" + std::to_string(steps) + ".pov";
    std::string png = work + "/pov_" + std::to_string(steps) + ".png";
    std::string log = work + "/pov_" + std::to_string(steps) + ".log";
    std::ofstream(pov) << text;
    std::string cmd = "povray +I" + pov + " +O" + png + " +W" + std::to_string(size) + " +H" +
                      std::to_string(size) + " +WT" + std::to_string(threads) +
                      " -A -D -P -V +FN File_Gamma=1.0 >" + log + " 2>&1";
    if (std::system(cmd.c_str()) != 0)
      throw std::runtime_error("povray failed (is it installed? bash tools/setup.sh): see " + log);
    // "Trace Time:       0 hours  0 minutes  0 seconds (0.793 seconds)"
    // "              using 1 thread(s) with 0.780 CPU-seconds total"
    std::string out = read_text(log);
    size_t at = out.find("Trace Time:");
    if (at == std::string::npos) throw std::runtime_error("no 'Trace Time' in " + log);
    double wall = std::atof(out.c_str() + out.find('(', at) + 1);
    size_t with = out.find(" with ", at);
    double cpu = with == std::string::npos ? kNaN : std::atof(out.c_str() + with + 6);
    t->keep(wall, cpu);
    return read_linear_png(png);
  }
};

struct Boxwood {
  std::string source;
  View view;
  RenderSettings base;

  Shot run(double tol, Timing* t, CacheCounters* cache) const {
    Scene s = open_source(source, {});  // every render starts with an empty working set
    RenderSettings rs = base;
    rs.tol_px = tol;
    double c0 = process_cpu_seconds();
    RenderResult r = render(s, view, rs);
    double cpu = process_cpu_seconds() - c0;
    if (r.time_s < t->wall) *cache = s.nodes->cache_counters();
    t->keep(r.time_s, cpu);
    return quantised(r);
  }
};

double rmse8(const Shot& a, const Shot& ref) {
  return rmse(a.image, ref.image);
}

}  // namespace

int pov_race(int argc, char** argv) {
  CLI::App app{"Boxwood against POV-Ray on the teapot's bicubic patches"};
  std::string scene = "bench/teapot_pov.json", pov = "../shared/peers/teapot.pov";
  std::string markdown_path, csv_path, plot_path, work = "/tmp";
  int size = 1024, threads = 1, repeats = 3;
  std::vector<double> tols{2, 1, 0.5, 0.25};
  std::vector<int> steps{3, 4, 5};
  double reference_tol = 0.05;
  int reference_steps = 7;
  app.add_option("--scene", scene, "Boxwood's scene")->capture_default_str();
  app.add_option("--pov", pov, "POV-Ray's scene (u_steps 4 v_steps 4 is edited)")
      ->capture_default_str();
  app.add_option("--size", size, "Square image size")->check(CLI::Range(16, 8192));
  app.add_option("--threads", threads, "Threads, both engines")->check(CLI::Range(1, 64));
  app.add_option("--repeats", repeats, "Each time is the best of this many")
      ->check(CLI::Range(1, 20));
  app.add_option("--tol-list", tols, "Boxwood's tolerances (px)")->delimiter(',');
  app.add_option("--steps-list", steps, "POV-Ray's u_steps")->delimiter(',');
  app.add_option("--reference-tol", reference_tol, "The fine reference: Boxwood at this --tol");
  app.add_option("--pov-reference-steps", reference_steps,
                 "POV-Ray's finest, compared with the reference (0: none)");
  app.add_option("--work", work, "Scratch folder for POV-Ray's files");
  app.add_option("--markdown", markdown_path, "Write the table here (else stdout)");
  app.add_option("--csv", csv_path, "Write the table as CSV here");
  app.add_option("--plot", plot_path, "Draw error against time into this PNG");
  CLI11_PARSE(app, argc, argv);
  for (double t : tols)
    if (!(t > 0)) throw std::invalid_argument("--tol-list: tolerances must be > 0");
  for (int s : steps)
    if (s < 1 || s > 9) throw std::invalid_argument("--steps-list: u_steps from 1 to 9");
  if (!plot_path.empty()) require_gnuplot();

  Povray p{read_text(pov), work, size, threads};
  Scene probe = open_source(scene, {});
  Boxwood b{scene, resolve_view(probe, {}), {}};
  b.base.width = b.base.height = size;
  b.base.threads = threads;

  std::fprintf(stderr, "pov_race: reference, Boxwood --tol %g\n", reference_tol);
  // The reference is compared in float; its time is one render's.
  Timing ref_time;
  CacheCounters ref_cache;
  Shot ref;
  {
    Scene s = open_source(scene, {});
    RenderSettings rs = b.base;
    rs.tol_px = reference_tol;
    double c0 = process_cpu_seconds();
    RenderResult r = render(s, b.view, rs);
    ref_time.keep(r.time_s, process_cpu_seconds() - c0);
    ref_cache = s.nodes->cache_counters();
    ref.image = std::move(r.image);
    ref.covered.resize(r.coverage.size());
    for (size_t i = 0; i < r.coverage.size(); ++i) ref.covered[i] = r.coverage[i] >= 0.5f;
  }

  std::vector<Timing> pov_t(steps.size()), box_t(tols.size());
  std::vector<Shot> pov_shot(steps.size()), box_shot(tols.size());
  std::vector<CacheCounters> box_cache(tols.size());
  for (int rep = 0; rep < repeats; ++rep) {
    for (size_t i = 0; i < steps.size(); ++i) {
      pov_shot[i] = p.run(steps[i], &pov_t[i]);
      std::fprintf(stderr, "pov_race: repeat %d, POV-Ray u_steps %d: %.3f s (best so far)\n",
                   rep + 1, steps[i], pov_t[i].wall);
    }
    for (size_t i = 0; i < tols.size(); ++i) {
      Shot s = b.run(tols[i], &box_t[i], &box_cache[i]);
      if (rep > 0 && s.image.rgb != box_shot[i].image.rgb)
        throw std::runtime_error("two Boxwood renders of one setting differ");
      box_shot[i] = std::move(s);
      std::fprintf(stderr, "pov_race: repeat %d, Boxwood --tol %g: %.3f s (best so far)\n", rep + 1,
                   tols[i], box_t[i].wall);
    }
  }
  Timing fine_t;
  Shot fine;
  if (reference_steps > 0) fine = p.run(reference_steps, &fine_t);

  // The yardstick: POV-Ray at u_steps 4 (its scene's own), else its first.
  size_t yard = 0;
  for (size_t i = 0; i < steps.size(); ++i)
    if (steps[i] == 4) yard = i;
  Table t;
  t.columns = {{"Boxwood --tol (px)", "tol", 2},
               {"POV-Ray u_steps", "u_steps", 0},
               {"time (s)", "time_s", 3},
               {"CPU (s)", "cpu_s", 3},
               {"time / POV-Ray u4", "time_ratio", 2},
               {"CPU / POV-Ray u4", "cpu_ratio", 2},
               {"RMSE", "rmse", 5},
               {"silhouette off (%)", "silhouette_pct", 3},
               {"expansions", "expansions", 0},
               {"peak working set (MB)", "peak_mb", 1}};
  double yw = pov_t[yard].wall, yc = pov_t[yard].cpu;
  for (size_t i = 0; i < steps.size(); ++i)
    t.add_row({kNaN, static_cast<double>(steps[i]), pov_t[i].wall, pov_t[i].cpu, pov_t[i].wall / yw,
               pov_t[i].cpu / yc, rmse8(pov_shot[i], ref), 100 * silhouette_off(pov_shot[i], ref),
               kNaN, kNaN});
  for (size_t i = 0; i < tols.size(); ++i)
    t.add_row({tols[i], kNaN, box_t[i].wall, box_t[i].cpu, box_t[i].wall / yw, box_t[i].cpu / yc,
               rmse8(box_shot[i], ref), 100 * silhouette_off(box_shot[i], ref),
               static_cast<double>(box_cache[i].expansions),
               static_cast<double>(box_cache[i].peak_bytes) / 1e6});
  if (reference_steps > 0)
    t.add_row({kNaN, static_cast<double>(reference_steps), fine_t.wall, fine_t.cpu,
               fine_t.wall / yw, fine_t.cpu / yc, rmse8(fine, ref), 100 * silhouette_off(fine, ref),
               kNaN, kNaN});
  t.add_row({reference_tol, kNaN, ref_time.wall, ref_time.cpu, ref_time.wall / yw,
             ref_time.cpu / yc, 0, 0, static_cast<double>(ref_cache.expansions),
             static_cast<double>(ref_cache.peak_bytes) / 1e6});

  std::string md = markdown(t);
  if (markdown_path.empty())
    std::fputs(md.c_str(), stdout);
  else
    write_file_atomically(markdown_path, md);
  if (!csv_path.empty()) write_file_atomically(csv_path, csv(t));
  if (!plot_path.empty()) {
    // Two series over one time axis: each row has one engine's error.
    Table pt;
    pt.columns = {{"time", "time_s", 3},
                  {"Boxwood", "boxwood", 5},
                  {"POV-Ray", "pov", 5},
                  {"rung", "rung", 2},
                  {"Boxwood silhouette", "boxwood_sil", 4},
                  {"POV-Ray silhouette", "pov_sil", 4}};
    for (size_t i = 0; i < tols.size(); ++i)
      pt.add_row({box_t[i].wall, rmse8(box_shot[i], ref), kNaN, tols[i],
                  100 * silhouette_off(box_shot[i], ref), kNaN});
    for (size_t i = 0; i < steps.size(); ++i)
      pt.add_row({pov_t[i].wall, kNaN, rmse8(pov_shot[i], ref), static_cast<double>(steps[i]), kNaN,
                  100 * silhouette_off(pov_shot[i], ref)});
    PlotSpec spec;
    spec.title = "The teapot against POV-Ray: error against time";
    spec.xlabel = "render time (s)";
    spec.ylabel = "RMSE against the reference (linear RGB)";
    spec.x = "time_s";
    spec.series = {{"boxwood", "Boxwood (label: --tol)"}, {"pov", "POV-Ray (label: u_steps)"}};
    spec.label = "rung";
    spec.label_all = true;
    write_plot(pt, spec, plot_path);
    PlotSpec sil = spec;
    sil.ylabel = "silhouette disagreement with the reference (% of covered pixels)";
    sil.series = {{"boxwood_sil", "Boxwood (label: --tol)"},
                  {"pov_sil", "POV-Ray (label: u_steps)"}};
    std::string sil_path = plot_path.substr(0, plot_path.size() - 4) + "_silhouette.png";
    write_plot(pt, sil, sil_path);
  }
  return 0;
}

}  // namespace boxwood

int main(int argc, char** argv) {
  try {
    return boxwood::pov_race(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "boxwood_pov_race: %s\n", e.what());
    return 1;
  }
}

// boxwood bench throughput|spp|lod|tol|coherence|working-set: the scaling,
// accuracy-versus-time, coherence and cache reports, each a Markdown table
// (stdout or --markdown), a CSV and (but coherence) a plot.
#include <cctype>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "base/atomic_file.h"
#include "base/paths.h"
#include "bench/report/reports.h"
#include "bench/report/working_set_report.h"
#include "cmd/commands.h"
#include "frontend/parse_values.h"
#include "frontend/render_request.h"
#include "frontend/source.h"
#include "store/access_trace_file.h"

namespace boxwood {

namespace {

struct BenchArgs {
  std::string source, view, size = "1024x768", markdown, csv, plot;
  int repeats = 3, threads = 0, spp = 1;
  double lod = 0, tol = 0.5, threshold = 0.01;
  // The knob of each report.
  std::string threads_list = "1,2", spp_list = "1,4,16", lod_list = "0,0.5,1,2,4",
              tol_list = "8,4,2,1,0.5,0.25";
  int reference_spp = 64;
  double reference_lod = 0, reference_tol = 0.05;
};

std::vector<double> parse_list(const std::string& flag, const std::string& v) {
  std::vector<double> out;
  for (const std::string& x : split(v, ',')) out.push_back(parse_number(flag, x));
  return out;
}

int checked_int(const std::string& flag, double v, int lo, int hi) {
  if (v != std::floor(v) || v < lo || v > hi) {
    char text[32];
    std::snprintf(text, sizeof text, "%g", v);
    throw std::invalid_argument(flag + ": " + text + " is not an integer from " +
                                std::to_string(lo) + " to " + std::to_string(hi));
  }
  return static_cast<int>(v);
}

std::vector<int> parse_int_list(const std::string& flag, const std::string& v, int lo, int hi) {
  std::vector<int> out;
  for (double x : parse_list(flag, v)) out.push_back(checked_int(flag, x, lo, hi));
  return out;
}

std::vector<double> parse_lod_list(const std::string& flag, const std::string& v) {
  std::vector<double> out = parse_list(flag, v);
  for (double x : out)
    if (x < 0) throw std::invalid_argument(flag + ": lod must be >= 0");
  return out;
}

std::vector<double> parse_tol_list(const std::string& flag, const std::string& v) {
  std::vector<double> out = parse_list(flag, v);
  for (double x : out)
    if (!(x > 0)) throw std::invalid_argument(flag + ": tol must be > 0");
  return out;
}

enum class Kind { Throughput, Spp, Lod, Tol, Coherence };

int run_bench(Kind kind, const BenchArgs& a) {
  // Every argument is checked before the first (possibly long) render.
  Size2 size = parse_size("--size", a.size);
  checked_int("--repeats", a.repeats, 1, 1000);
  checked_int("--threads", a.threads, 0, 1024);
  checked_int("--spp", a.spp, 1, 65536);
  if (a.lod < 0) throw std::invalid_argument("--lod must be >= 0");
  if (!(a.tol > 0)) throw std::invalid_argument("--tol must be > 0");
  if (!(a.threshold >= 0)) throw std::invalid_argument("--diff-threshold must be >= 0");
  std::vector<int> threads, spp;
  std::vector<double> lod, tol;
  if (kind == Kind::Throughput) threads = parse_int_list("--threads-list", a.threads_list, 1, 1024);
  if (kind == Kind::Spp) {
    spp = parse_int_list("--spp-list", a.spp_list, 1, 65536);
    checked_int("--reference-spp", a.reference_spp, 1, 65536);
  }
  if (kind == Kind::Lod) {
    lod = parse_lod_list("--lod-list", a.lod_list);
    if (a.reference_lod < 0) throw std::invalid_argument("--reference-lod must be >= 0");
  }
  if (kind == Kind::Tol) {
    tol = parse_tol_list("--tol-list", a.tol_list);
    if (!(a.reference_tol > 0)) throw std::invalid_argument("--reference-tol must be > 0");
  }
  if (!a.markdown.empty()) check_destination(a.markdown);
  if (!a.csv.empty()) check_destination(a.csv);
  if (!a.plot.empty()) {
    if (kind == Kind::Coherence)
      throw std::invalid_argument("--plot: the coherence report has no plot");
    check_destination(a.plot);
    if (a.plot.size() < 4 || a.plot.compare(a.plot.size() - 4, 4, ".png") != 0)
      throw std::invalid_argument("--plot: '" + a.plot + "' must end in .png");
    require_gnuplot();
  }

  Scene scene = open_source(a.source, {});
  BenchTarget t;
  t.source = a.source;
  t.scene = &scene;
  t.view = resolve_view(scene, {.name = a.view});
  t.base.width = size.w;
  t.base.height = size.h;
  t.base.spp = a.spp;
  t.base.lod_px = a.lod;
  t.base.tol_px = a.tol;
  t.base.threads = a.threads;
  t.repeats = a.repeats;
  t.log = [](const std::string& line) { std::fprintf(stderr, "bench: %s\n", line.c_str()); };
  t.reopen = [&a](bool keep) { return open_source(a.source, {.keep_expansions = keep}); };

  Report r = kind == Kind::Throughput ? throughput_report(t, threads)
             : kind == Kind::Spp      ? spp_report(t, spp, a.reference_spp, a.threshold)
             : kind == Kind::Lod      ? lod_report(t, lod, a.reference_lod, a.threshold)
             : kind == Kind::Tol      ? tol_report(t, tol, a.reference_tol, a.threshold)
                                      : coherence_report(t);
  std::string md = report_markdown(r);
  if (a.markdown.empty())
    std::fputs(md.c_str(), stdout);
  else
    write_file_atomically(a.markdown, md);
  if (!a.csv.empty()) write_file_atomically(a.csv, csv(r.table));
  if (!a.plot.empty()) write_plot(r.table, r.plot, a.plot);
  return 0;
}

// `bench working-set TRACE...`: from traces, not renders.
struct WorkingSetArgs {
  std::vector<std::string> traces;  // LABEL=PATH or PATH
  std::string budgets_mb, taus = "1024,16384,131072", markdown, csv, plot, window_plot;
};

void check_plot_path(const std::string& flag, const std::string& path) {
  check_destination(path);
  if (path.size() < 4 || path.compare(path.size() - 4, 4, ".png") != 0)
    throw std::invalid_argument(flag + ": '" + path + "' must end in .png");
  require_gnuplot();
}

int run_working_set(const WorkingSetArgs& a) {
  std::vector<uint64_t> budgets, taus;
  if (!a.budgets_mb.empty())
    for (double mb : parse_list("--budgets-mb", a.budgets_mb))
      budgets.push_back(megabytes("--budgets-mb", mb));
  for (int tau : parse_int_list("--tau", a.taus, 1, 1 << 30))
    taus.push_back(static_cast<uint64_t>(tau));
  for (const std::string* p : {&a.markdown, &a.csv})
    if (!p->empty()) check_destination(*p);
  if (!a.plot.empty()) check_plot_path("--plot", a.plot);
  if (!a.window_plot.empty()) check_plot_path("--window-plot", a.window_plot);
  std::vector<LabelledTrace> traces;
  for (const std::string& arg : a.traces) {
    size_t eq = arg.find('=');
    std::string path = eq == std::string::npos ? arg : arg.substr(eq + 1);
    std::string label = eq == std::string::npos ? base_of(path) : arg.substr(0, eq);
    if (eq == std::string::npos && label.find('.') != std::string::npos)
      label.resize(label.find('.'));
    for (char& c : label)
      if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    AccessTraceFile f = read_access_trace(path);
    traces.push_back({label, f.pixels, std::move(f.accesses)});
  }
  WorkingSetReports r = working_set_reports(traces, budgets, taus);
  std::string md = report_markdown(r.misses) + "\n" + report_markdown(r.window);
  if (a.markdown.empty())
    std::fputs(md.c_str(), stdout);
  else
    write_file_atomically(a.markdown, md);
  if (!a.csv.empty()) write_file_atomically(a.csv, csv(r.misses.table));
  if (!a.plot.empty()) write_plot(r.misses.table, r.misses.plot, a.plot);
  if (!a.window_plot.empty())
    write_plot(r.window_series.table, r.window_series.plot, a.window_plot);
  return 0;
}

CLI::App* add_report(CLI::App* bench, const std::string& name, const std::string& what,
                     BenchArgs& a) {
  CLI::App* c = bench->add_subcommand(name, what);
  c->add_option("source", a.source, "Scene file, store, or builtin:NAME")->required();
  c->add_option("--view", a.view, "Named view of the scene (default: its first)");
  c->add_option("--size", a.size, "Image size WxH")->capture_default_str();
  c->add_option("--repeats", a.repeats, "Each time is the best of this many renders")
      ->capture_default_str();
  c->add_option("--markdown", a.markdown, "Write the Markdown table here instead of stdout");
  c->add_option("--csv", a.csv, "Write the table as CSV here");
  c->add_option("--plot", a.plot, "Draw the plot into this PNG (needs gnuplot)");
  return c;
}

}  // namespace

Command add_bench_command(CLI::App& app) {
  auto a = std::make_shared<BenchArgs>();
  CLI::App* bench = app.add_subcommand("bench", "Scaling and accuracy-versus-time reports");
  bench->require_subcommand(1);

  CLI::App* tp = add_report(bench, "throughput", "Mrays/s against thread count", *a);
  tp->add_option("--threads-list", a->threads_list, "Thread counts, comma-separated")
      ->capture_default_str();
  tp->add_option("--spp", a->spp, "Samples per pixel")->capture_default_str();
  tp->add_option("--lod", a->lod, "Resolution clipping, pixels")->capture_default_str();

  CLI::App* spp = add_report(bench, "spp", "Error and time of samples per pixel", *a);
  spp->add_option("--spp-list", a->spp_list, "Samples per pixel, comma-separated")
      ->capture_default_str();
  spp->add_option("--reference-spp", a->reference_spp, "Samples per pixel of the reference")
      ->capture_default_str();
  spp->add_option("--lod", a->lod, "Resolution clipping, pixels")->capture_default_str();

  CLI::App* lod = add_report(bench, "lod", "Error and time of resolution clipping", *a);
  lod->add_option("--lod-list", a->lod_list, "Resolution limits in pixels, comma-separated")
      ->capture_default_str();
  lod->add_option("--reference-lod", a->reference_lod, "Resolution limit of the reference")
      ->capture_default_str();
  lod->add_option("--spp", a->spp, "Samples per pixel")->capture_default_str();

  CLI::App* tol = add_report(bench, "tol", "Error and time of the subdivision tolerance", *a);
  tol->add_option("--tol-list", a->tol_list, "Tolerances in pixels, comma-separated")
      ->capture_default_str();
  tol->add_option("--reference-tol", a->reference_tol, "Tolerance of the reference")
      ->capture_default_str();
  tol->add_option("--spp", a->spp, "Samples per pixel")->capture_default_str();

  CLI::App* coherence = add_report(
      bench, "coherence", "Time with expansions kept against re-expanding for every ray", *a);
  coherence->add_option("--tol", a->tol, "Subdivision tolerance, pixels")->capture_default_str();
  coherence->add_option("--spp", a->spp, "Samples per pixel")->capture_default_str();
  coherence->add_option("--threads", a->threads, "Worker threads (0: all cores)")
      ->capture_default_str();

  auto w = std::make_shared<WorkingSetArgs>();
  CLI::App* ws = bench->add_subcommand(
      "working-set",
      "From access traces (render --trace-accesses): LRU and MIN misses at every budget, "
      "Denning's working set W(t, tau)");
  ws->add_option("trace", w->traces, "Traces, each PATH or LABEL=PATH")->required();
  ws->add_option("--budgets-mb", w->budgets_mb,
                 "Budgets for the table, MB, comma-separated (default: 21 from the largest "
                 "block to everything)");
  ws->add_option("--tau", w->taus, "Windows of W(t, tau), pixels, comma-separated")
      ->capture_default_str();
  ws->add_option("--markdown", w->markdown, "Write the Markdown tables here instead of stdout");
  ws->add_option("--csv", w->csv, "Write the miss table as CSV here");
  ws->add_option("--plot", w->plot, "Draw miss ratio against budget into this PNG");
  ws->add_option("--window-plot", w->window_plot, "Draw W(t, tau) against t into this PNG");

  for (CLI::App* c : {spp, lod, tol}) {
    c->add_option("--threads", a->threads, "Worker threads (0: all cores)")->capture_default_str();
    c->add_option("--diff-threshold", a->threshold,
                  "A pixel is off when a channel differs by more than this (linear)")
        ->capture_default_str();
  }
  return [a, w, tp, spp, lod, tol, coherence, ws] {
    if (ws->parsed()) return run_working_set(*w);
    Kind k = tp->parsed()    ? Kind::Throughput
             : spp->parsed() ? Kind::Spp
             : lod->parsed() ? Kind::Lod
             : tol->parsed() ? Kind::Tol
                             : Kind::Coherence;
    if (k == Kind::Coherence && coherence->count("--threads") == 0) a->threads = 1;
    return run_bench(k, *a);
  };
}

}  // namespace boxwood

#include "bench/report/reports.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <thread>
#include <utility>

#include "bench/report/ladder.h"

namespace boxwood {

namespace {

std::string fmt(const char* spec, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, spec, v);
  return buf;
}

uint64_t total(const TraceCounters& c) {
  uint64_t n = 0;
  for (uint64_t r : c.rays) n += r;
  return n;
}

std::string ray_breakdown(const TraceCounters& c) {
  std::string s = std::to_string(total(c)) + " rays:";
  for (int k = 0; k < kRayTypes; ++k)
    if (c.rays[k] || k == 0)
      s += std::string(k ? "," : "") + " " + std::to_string(c.rays[k]) + " " +
           ray_type_name(static_cast<RayType>(k));
  return s;
}

// "`builtin:city`, view `default`, 1024x768"
std::string target_line(const BenchTarget& t) {
  return "`" + t.source + "`, view `" + t.view.name + "`, " + std::to_string(t.base.width) + "x" +
         std::to_string(t.base.height);
}

std::string threads_text(int threads) {
  return threads == 0 ? "all cores"
                      : std::to_string(threads) + " thread" + (threads > 1 ? "s" : "");
}

std::string best_of_text(int repeats) {
  return repeats == 1 ? "one render" : "best of " + std::to_string(repeats) + " renders";
}

void say(const BenchTarget& t, const std::string& line) {
  if (t.log) t.log(line);
}

// One knob of the render settings stepped through `values`.
LadderSpec knob_spec(const BenchTarget& t, Column knob, std::vector<double> values,
                     double reference, double threshold) {
  LadderSpec spec;
  spec.parameter = std::move(knob);
  spec.values = std::move(values);
  spec.reference = reference;
  spec.repeats = t.repeats;
  spec.threshold = threshold;
  return spec;
}

Report ladder_report(const BenchTarget& t, const LadderSpec& spec, const RungRenderer& render,
                     const std::string& title, const std::string& settings) {
  auto log = [&](const LadderRung& r) {
    say(t, spec.parameter.key + " " + fmt("%g", r.value) + ": " + fmt("%.3f", r.seconds) +
               " s, rmse " + fmt("%.5f", r.rmse) + (r.reference ? " (reference)" : ""));
  };
  Report rep;
  rep.title = title;
  rep.table = ladder_table(spec, run_ladder(spec, render, log));
  rep.plot = ladder_plot(spec, title);
  rep.caption = target_line(t) + ", " + settings + ", " + threads_text(t.base.threads) +
                "; time: " + best_of_text(t.repeats) + "; reference: " + spec.parameter.key + " " +
                fmt("%g", spec.reference) + "; pixels off: largest channel difference above " +
                fmt("%g", spec.threshold) + " (linear); Mrays/s counts rays of every type.";
  return rep;
}

}  // namespace

Report throughput_report(const BenchTarget& t, const std::vector<int>& threads) {
  if (threads.empty()) throw std::invalid_argument("a throughput report needs a thread count");
  Scene primary_only = *t.scene;
  primary_only.effects = Effects{false, false, false, 0};
  std::vector<BestOf> primary(threads.size()), full(threads.size());
  for (int rep = 0; rep < t.repeats; ++rep) {
    for (size_t i = 0; i < threads.size(); ++i) {
      RenderSettings s = t.base;
      s.threads = threads[i];
      primary[i].run([&] { return render(primary_only, t.view, s); });
      full[i].run([&] { return render(*t.scene, t.view, s); });
      say(t, "repeat " + std::to_string(rep + 1) + ", " + threads_text(threads[i]) + ": " +
                 fmt("%.3f", primary[i].seconds()) + " s primary-only, " +
                 fmt("%.3f", full[i].seconds()) + " s full (best so far)");
    }
  }
  const TraceCounters& pc = primary[0].first().counters;
  if (total(pc) != pc.rays[0])
    throw std::runtime_error("with every effect off the render still traced secondary rays");

  Report r;
  r.title = "Primary-ray throughput";
  r.table.columns = {{"threads", "threads", 0},
                     {"primary-only time (s)", "primary_s", 3},
                     {"primary-only Mrays/s", "primary_mrays_s", 3},
                     {"primary-only speedup", "primary_speedup", 2},
                     {"primary-only cores busy", "primary_cores", 2},
                     {"full-shading time (s)", "full_s", 3},
                     {"full-shading Mrays/s (all rays)", "full_mrays_s", 3},
                     {"full-shading speedup", "full_speedup", 2},
                     {"full-shading cores busy", "full_cores", 2}};
  for (size_t i = 0; i < threads.size(); ++i) {
    double ps = primary[i].seconds(), fs = full[i].seconds();
    r.table.add_row({static_cast<double>(threads[i]), ps,
                     static_cast<double>(pc.rays[0]) / ps / 1e6, primary[0].seconds() / ps,
                     primary[i].cpu_seconds() / ps, fs,
                     static_cast<double>(total(full[i].first().counters)) / fs / 1e6,
                     full[0].seconds() / fs, full[i].cpu_seconds() / fs});
  }
  r.caption = target_line(t) + ", " + std::to_string(t.base.spp) + " spp, lod " +
              fmt("%g", t.base.lod_px) + "; time: " + best_of_text(t.repeats) +
              ", thread counts interleaved in each repeat; speedup against the first "
              "row; cores busy: CPU time of the process over wall time (below the thread count "
              "when other jobs held the cores). Primary-only: the scene with every effect off (" +
              ray_breakdown(pc) + "); full shading: the scene's own effects (" +
              ray_breakdown(full[0].first().counters) + ").";
  r.plot.title = r.title;
  r.plot.xlabel = "threads";
  r.plot.ylabel = "Mrays/s";
  r.plot.x = "threads";
  r.plot.series = {{"primary_mrays_s", "primary rays only"},
                   {"full_mrays_s", "full shading (all rays)"}};
  r.plot.integer_xtics = true;
  return r;
}

Report spp_report(const BenchTarget& t, const std::vector<int>& spp, int reference_spp,
                  double threshold) {
  LadderSpec spec = knob_spec(t, {"spp", "spp", 0}, std::vector<double>(spp.begin(), spp.end()),
                              reference_spp, threshold);
  auto render_at = [&](double v) {
    RenderSettings s = t.base;
    s.spp = static_cast<int>(v);
    return render(*t.scene, t.view, s);
  };
  return ladder_report(t, spec, render_at, "Samples per pixel: error against time",
                       "lod " + fmt("%g", t.base.lod_px));
}

Report lod_report(const BenchTarget& t, const std::vector<double>& lod, double reference_lod,
                  double threshold) {
  LadderSpec spec = knob_spec(t, {"lod (px)", "lod", 2}, lod, reference_lod, threshold);
  auto render_at = [&](double v) {
    RenderSettings s = t.base;
    s.lod_px = v;
    return render(*t.scene, t.view, s);
  };
  return ladder_report(t, spec, render_at, "Resolution clipping: error against time",
                       std::to_string(t.base.spp) + " spp");
}

Report tol_report(const BenchTarget& t, const std::vector<double>& tol, double reference_tol,
                  double threshold) {
  LadderSpec spec = knob_spec(t, {"tol (px)", "tol", 3}, tol, reference_tol, threshold);
  auto render_at = [&](double v) {
    RenderSettings s = t.base;
    s.tol_px = v;
    return render(t.reopen(true), t.view, s);
  };
  Report r = ladder_report(t, spec, render_at, "Subdivision tolerance: error against time",
                           std::to_string(t.base.spp) + " spp");
  r.caption +=
      " Every render starts with an empty working set (its time excludes opening the "
      "source).";
  return r;
}

Report coherence_report(const BenchTarget& t) {
  BestOf kept, discarded;
  std::vector<CacheCounters> cache(2);
  for (int rep = 0; rep < t.repeats; ++rep) {
    for (int keep = 1; keep >= 0; --keep) {
      BestOf& b = keep ? kept : discarded;
      b.run([&] {
        Scene s = t.reopen(keep == 1);
        RenderResult r = render(s, t.view, t.base);
        // The counters of the fastest run are those reported.
        if (b.runs() == 0 || r.time_s < b.seconds()) cache[keep] = s.nodes->cache_counters();
        return r;
      });
      say(t, std::string(keep ? "kept" : "discarded") + ", repeat " + std::to_string(rep + 1) +
                 ": " + fmt("%.3f", b.seconds()) + " s (best so far)");
    }
  }
  if (kept.first().image.rgb != discarded.first().image.rgb)
    throw std::runtime_error("discarding expansions changed the image");

  Report r;
  r.title = "Object-space coherence";
  r.table.columns = {{"expansions kept", "kept", 0},
                     {"time (s)", "time_s", 3},
                     {"time / kept", "time_ratio", 2},
                     {"expansions", "expansions", 0},
                     {"expansions / kept", "expansion_ratio", 1},
                     {"subdivision (s)", "subdivision_s", 3},
                     {"subdivision (%)", "subdivision_pct", 1},
                     {"search and shading (%)", "other_pct", 1}};
  for (int keep = 1; keep >= 0; --keep) {
    const BestOf& b = keep ? kept : discarded;
    double subdivision = static_cast<double>(cache[keep].expand_ns) * 1e-9;
    // Expander time is summed over threads; the render's over wall time.
    int threads =
        t.base.threads > 0 ? t.base.threads : static_cast<int>(std::thread::hardware_concurrency());
    double busy = b.seconds() * std::max(threads, 1);
    r.table.add_row(
        {static_cast<double>(keep), b.seconds(), b.seconds() / kept.seconds(),
         static_cast<double>(cache[keep].expansions),
         static_cast<double>(cache[keep].expansions) / static_cast<double>(cache[1].expansions),
         subdivision, 100 * subdivision / busy, 100 * (1 - subdivision / busy)});
  }
  r.caption = target_line(t) + ", " + std::to_string(t.base.spp) + " spp, tol " +
              fmt("%g", t.base.tol_px) + " px, " + threads_text(t.base.threads) +
              "; time: " + best_of_text(t.repeats) +
              " (the render alone, each starting with an empty working set of unlimited "
              "budget), kept and discarded interleaved; subdivision: time inside expanders "
              "over the render's thread time; the images are identical.";
  return r;
}

std::string report_markdown(const Report& r) {
  return r.caption + "\n\n" + markdown(r.table);
}

}  // namespace boxwood

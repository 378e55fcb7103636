#include "bench/report/ladder.h"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace boxwood {

double process_cpu_seconds() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  auto sec = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_usec) * 1e-6;
  };
  return sec(u.ru_utime) + sec(u.ru_stime);
}

void BestOf::run(const std::function<RenderResult()>& render) {
  double cpu0 = process_cpu_seconds();
  auto start = std::chrono::steady_clock::now();
  RenderResult r = render();
  double s = r.time_s > 0
                 ? r.time_s
                 : std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  double cpu = process_cpu_seconds() - cpu0;
  if (runs_ > 0 && (r.image.width != first_.image.width || r.image.height != first_.image.height ||
                    r.image.rgb != first_.image.rgb))
    throw std::runtime_error("two renders of the same setting gave different images");
  if (runs_ == 0) first_ = std::move(r);
  if (runs_ == 0 || s < best_s_) {
    best_s_ = s;
    best_cpu_s_ = cpu;
  }
  ++runs_;
}

BestOf best_of(int repeats, const std::function<RenderResult()>& render) {
  if (repeats < 1) throw std::invalid_argument("repeats must be at least 1");
  BestOf b;
  for (int i = 0; i < repeats; ++i) b.run(render);
  return b;
}

double fraction_differing(const Image& a, const Image& b, double threshold) {
  if (a.width != b.width || a.height != b.height) throw std::invalid_argument("size mismatch");
  size_t pixels = a.rgb.size() / 3, differing = 0;
  for (size_t p = 0; p < pixels; ++p) {
    float d = 0;
    for (size_t c = 0; c < 3; ++c) d = std::max(d, std::abs(a.rgb[3 * p + c] - b.rgb[3 * p + c]));
    if (d > threshold) ++differing;
  }
  return pixels ? static_cast<double>(differing) / static_cast<double>(pixels) : 0;
}

double silhouette_disagreement(const std::vector<float>& coverage,
                               const std::vector<float>& reference) {
  if (coverage.size() != reference.size()) throw std::invalid_argument("size mismatch");
  size_t covered = 0, disagree = 0;
  for (size_t p = 0; p < coverage.size(); ++p) {
    bool in_ref = reference[p] >= 0.5f;
    covered += in_ref;
    disagree += in_ref != (coverage[p] >= 0.5f);
  }
  if (covered == 0) return disagree == 0 ? 0 : 1;
  return static_cast<double>(disagree) / static_cast<double>(covered);
}

namespace {

uint64_t all_rays(const TraceCounters& c) {
  uint64_t n = 0;
  for (uint64_t r : c.rays) n += r;
  return n;
}

LadderRung rung(double value, const BestOf& b, const RenderResult& reference,
                const LadderSpec& spec) {
  const RenderResult& r = b.first();
  return {value,
          b.seconds(),
          rmse(r.image, reference.image),
          fraction_differing(r.image, reference.image, spec.threshold),
          silhouette_disagreement(r.coverage, reference.coverage),
          all_rays(r.counters),
          value == spec.reference};
}

}  // namespace

std::vector<LadderRung> run_ladder(const LadderSpec& spec, const RungRenderer& render,
                                   const std::function<void(const LadderRung&)>& progress) {
  if (spec.values.empty()) throw std::invalid_argument("a ladder needs at least one value");
  auto at = [&](double v) { return best_of(spec.repeats, [&render, v] { return render(v); }); };
  BestOf ref = at(spec.reference);
  const RenderResult& reference = ref.first();
  std::vector<double> values = spec.values;
  if (std::find(values.begin(), values.end(), spec.reference) == values.end())
    values.push_back(spec.reference);
  std::vector<LadderRung> rungs;
  for (double v : values) {
    rungs.push_back(v == spec.reference ? rung(v, ref, reference, spec)
                                        : rung(v, at(v), reference, spec));
    if (progress) progress(rungs.back());
  }
  return rungs;
}

Table ladder_table(const LadderSpec& spec, const std::vector<LadderRung>& rungs) {
  Table t;
  t.columns = {spec.parameter,
               {"time (s)", "time_s", 3},
               {"time / reference", "time_ratio", 3},
               {"RMSE", "rmse", 5},
               {"pixels off (%)", "differing_pct", 2},
               {"silhouette off (%)", "silhouette_pct", 2},
               {"Mrays/s", "mrays_s", 2}};
  double ref_s = std::numeric_limits<double>::quiet_NaN();
  for (const LadderRung& r : rungs)
    if (r.reference) ref_s = r.seconds;
  for (const LadderRung& r : rungs)
    t.add_row({r.value, r.seconds, r.seconds / ref_s, r.rmse, 100 * r.differing, 100 * r.silhouette,
               static_cast<double>(r.rays) / r.seconds / 1e6});
  return t;
}

PlotSpec ladder_plot(const LadderSpec& spec, const std::string& title) {
  PlotSpec p;
  p.title = title;
  p.xlabel = "render time (s)";
  p.ylabel = "RMSE against the reference (linear RGB)";
  p.x = "time_s";
  p.series = {{"rmse", spec.parameter.name}};
  p.label = spec.parameter.key;
  p.label_prefix = spec.parameter.key + " ";
  return p;
}

}  // namespace boxwood

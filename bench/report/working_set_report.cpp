#include "bench/report/working_set_report.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "bench/report/cache_analysis.h"

namespace boxwood {

namespace {

constexpr double kMB = 1048576.0;
constexpr int kBins = 400;  // points of the W(t, τ) plot

double real(uint64_t v) {
  return static_cast<double>(v);
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

std::vector<uint64_t> default_budgets(const std::vector<LabelledTrace>& traces) {
  // From the largest block (below it nearly everything misses) to all of them.
  uint64_t most = 0, largest = 1;
  for (const LabelledTrace& t : traces) {
    most = std::max(most, distinct_bytes(t.accesses));
    for (const BlockAccess& a : t.accesses) largest = std::max(largest, a.bytes);
  }
  std::vector<uint64_t> out;
  if (most == 0) return out;
  double lo = real(std::min(largest, most)), hi = real(most);
  constexpr int kSteps = 20;
  for (int i = 0; i <= kSteps; ++i)
    out.push_back(static_cast<uint64_t>(lo * std::pow(hi / lo, i / double{kSteps})));
  out.back() = most;
  return out;
}

}  // namespace

WorkingSetReports working_set_reports(const std::vector<LabelledTrace>& traces,
                                      std::vector<uint64_t> budgets,
                                      const std::vector<uint64_t>& taus) {
  if (traces.empty()) throw std::invalid_argument("no trace to analyse");
  if (budgets.empty()) budgets = default_budgets(traces);
  std::sort(budgets.begin(), budgets.end());
  WorkingSetReports out;

  Report& m = out.misses;
  m.title = "Miss ratio against the working set's budget";
  m.table.columns = {{"budget (MB)", "budget_mb", 3}};
  for (const LabelledTrace& t : traces) {
    m.table.columns.push_back({t.label + ": LRU miss ratio", t.label + "_lru", 4});
    m.table.columns.push_back({t.label + ": MIN miss ratio", t.label + "_min", 4});
    m.table.columns.push_back({t.label + ": LRU / MIN", t.label + "_lru_over_min", 2});
  }
  std::vector<std::vector<double>> rows(budgets.size());
  for (size_t b = 0; b < budgets.size(); ++b) rows[b].push_back(real(budgets[b]) / kMB);
  std::string timing;
  for (const LabelledTrace& t : traces) {
    auto start = std::chrono::steady_clock::now();
    std::vector<uint64_t> d = lru_stack_distances(t.accesses);
    double lru_s = seconds_since(start);
    start = std::chrono::steady_clock::now();
    double n = real(access_count(t.accesses));
    for (size_t b = 0; b < budgets.size(); ++b) {
      double lru = real(lru_misses(d, budgets[b])) / n;
      double min = real(min_misses(t.accesses, budgets[b])) / n;
      rows[b].insert(rows[b].end(), {lru, min, min > 0 ? lru / min : NAN});
    }
    char line[256];
    std::snprintf(line, sizeof line,
                  "%s%s: %.0f accesses in %zu records, %.2f MB of distinct blocks; the LRU curve "
                  "(every budget) in %.2f s, MIN at %zu budgets in %.2f s",
                  timing.empty() ? "" : "; ", t.label.c_str(), n, t.accesses.size(),
                  real(distinct_bytes(t.accesses)) / kMB, lru_s, budgets.size(),
                  seconds_since(start));
    timing += line;
  }
  for (auto& r : rows) m.table.add_row(std::move(r));
  m.caption =
      "LRU by Mattson's one-pass stack algorithm weighted by bytes; MIN is Belady's "
      "(evict the block used farthest ahead), the bound no online policy beats for blocks "
      "of one size. Misses count every access to the working set. " +
      timing + ".";
  m.plot.title = m.title;
  m.plot.xlabel = "working-set budget (MB)";
  m.plot.ylabel = "miss ratio";
  m.plot.x = "budget_mb";
  m.plot.logx = true;
  for (const LabelledTrace& t : traces) {
    m.plot.series.push_back({t.label + "_lru", t.label + ": LRU"});
    m.plot.series.push_back({t.label + "_min", t.label + ": MIN"});
  }

  Report& w = out.window;
  w.title = "Denning's working set W(t, τ)";
  w.table.columns = {{"trace", "trace", 0},
                     {"τ (pixels)", "tau", 0},
                     {"mean W (MB)", "mean_mb", 3},
                     {"largest W (MB)", "max_mb", 3},
                     {"all blocks (MB)", "all_mb", 3}};
  Report& ws = out.window_series;
  ws.title = "W(t, τ) over the render";
  ws.table.columns = {{"pixel", "t", 0}};
  std::vector<std::vector<double>> series(kBins);
  uint64_t longest = 0;
  for (const LabelledTrace& t : traces) longest = std::max(longest, t.pixels);
  for (int i = 0; i < kBins; ++i) series[i].push_back((i + 0.5) * real(longest) / kBins);
  for (size_t k = 0; k < traces.size(); ++k) {
    const LabelledTrace& t = traces[k];
    double all = real(distinct_bytes(t.accesses)) / kMB;
    for (uint64_t tau : taus) {
      std::vector<uint64_t> wt = working_set_bytes(t.accesses, t.pixels, tau);
      double sum = 0, most = 0;
      for (uint64_t v : wt) sum += real(v), most = std::max(most, real(v));
      w.table.add_row({static_cast<double>(k), static_cast<double>(tau),
                       wt.empty() ? NAN : sum / real(wt.size()) / kMB, most / kMB, all});
      std::string key = t.label + "_w" + std::to_string(tau);
      ws.table.columns.push_back({t.label + ": W(t, " + std::to_string(tau) + ") (MB)", key, 3});
      ws.plot.series.push_back({key, t.label + ", τ = " + std::to_string(tau)});
      for (int i = 0; i < kBins; ++i) {  // the bin's mean (NaN past this trace's end)
        uint64_t a = i * t.pixels / kBins, b = (i + 1) * t.pixels / kBins;
        double s = 0;
        for (uint64_t j = a; j < b; ++j) s += real(wt[j]);
        series[i].push_back(b > a ? s / real(b - a) / kMB : NAN);
      }
    }
  }
  for (auto& r : series) ws.table.add_row(std::move(r));
  std::string names;
  for (size_t k = 0; k < traces.size(); ++k)
    names += (k ? ", " : "") + std::to_string(k) + " = " + traces[k].label;
  w.caption =
      "The bytes of the distinct blocks used in the last τ pixels, over every pixel t of "
      "the render (trace " +
      names + ").";
  ws.plot.title = ws.title;
  ws.plot.xlabel = "pixel (render order)";
  ws.plot.ylabel = "W(t, τ) (MB)";
  ws.plot.x = "t";
  return out;
}

}  // namespace boxwood

// `boxwood bench working-set`: one render's access trace, or several (the same
// view in tile and in scattered order, say), analysed for every budget at once
// (bench/report/cache_analysis.h) instead of a sweep of renders.
#pragma once
#include <string>
#include <vector>

#include "bench/report/reports.h"
#include "core/access_trace.h"

namespace boxwood {

struct LabelledTrace {
  std::string label;  // a word: it names the table's and the plot's columns
  uint64_t pixels = 0;
  std::vector<BlockAccess> accesses;
};

struct WorkingSetReports {
  Report misses;         // LRU and MIN miss ratio against the budget, a column pair per trace
  Report window;         // Denning's W(t, τ): mean and largest, per trace and τ
  Report window_series;  // W(t, τ) against t, in bins, for a plot
};

// `budgets`: bytes (empty: a geometric ladder up to the largest trace's
// distinct bytes); `taus`: windows in pixels.
WorkingSetReports working_set_reports(const std::vector<LabelledTrace>& traces,
                                      std::vector<uint64_t> budgets,
                                      const std::vector<uint64_t>& taus);

}  // namespace boxwood

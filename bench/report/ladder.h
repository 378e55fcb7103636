// Timing renders, and the accuracy ladder: one knob stepped through values,
// each rung timed and compared with a reference render. A new ladder (patch
// tolerance, voxel size, cache budget) is a LadderSpec and a RungRenderer.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "bench/report/plot.h"
#include "bench/report/table.h"
#include "core/render.h"

namespace boxwood {

// Processor time of the whole process (all threads), seconds: on a shared
// machine it measures the work where wall time measures the neighbours too.
double process_cpu_seconds();

// The best wall time of repeated renders of one setting. Every repeat must give
// the same image, bit for bit (the renderer is deterministic; a benchmark that
// saw otherwise would be measuring a bug).
class BestOf {
 public:
  // Runs `render` once and times it: the render's own time_s when it has one
  // (so that setting up a render is not counted), else the whole call. Throws
  // std::runtime_error when its image differs from the first run's.
  void run(const std::function<RenderResult()>& render);
  double seconds() const { return best_s_; }
  // The CPU time of the process (every thread) during the fastest run: over
  // seconds(), how many cores the render kept busy. Fewer than its threads
  // means they waited for cores other jobs held.
  double cpu_seconds() const { return best_cpu_s_; }
  int runs() const { return runs_; }
  const RenderResult& first() const { return first_; }

 private:
  double best_s_ = 0, best_cpu_s_ = 0;
  int runs_ = 0;
  RenderResult first_;
};

BestOf best_of(int repeats, const std::function<RenderResult()>& render);

// The fraction of pixels whose largest channel difference exceeds `threshold`
// (linear light); the images must match in size.
double fraction_differing(const Image& a, const Image& b, double threshold);

// Silhouette disagreement: the pixels covered (coverage >= 1/2) in one render
// and not in the other, as a fraction of those covered in `reference`
// (0 when both are empty).
double silhouette_disagreement(const std::vector<float>& coverage,
                               const std::vector<float>& reference);

struct LadderSpec {
  Column parameter;            // the knob: {"spp", "spp", 0}
  std::vector<double> values;  // the rungs, in the order reported
  double reference = 0;        // the knob's value for the reference image
  int repeats = 3;             // each rung's time is the best of this many renders
  double threshold = 0.01;     // for fraction_differing
};

struct LadderRung {
  double value = 0;
  double seconds = 0;  // best of spec.repeats
  double rmse = 0, differing = 0, silhouette = 0;
  uint64_t rays = 0;  // of every type
  bool reference = false;
};

// Renders the scene with the knob at `value`.
using RungRenderer = std::function<RenderResult(double value)>;

// The reference first, then every rung; the reference is a rung of its own
// (listed last) unless it is one of the values. `progress`, when set, hears of
// each rung as it finishes.
std::vector<LadderRung> run_ladder(const LadderSpec& spec, const RungRenderer& render,
                                   const std::function<void(const LadderRung&)>& progress = {});

// Columns: the knob, time_s, time_ratio (to the reference), rmse,
// differing_pct, silhouette_pct, mrays_s (all ray types).
Table ladder_table(const LadderSpec& spec, const std::vector<LadderRung>& rungs);

// Error against time, each point labelled with its rung.
PlotSpec ladder_plot(const LadderSpec& spec, const std::string& title);

}  // namespace boxwood

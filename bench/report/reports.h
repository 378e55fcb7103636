// The reports of `boxwood bench`: primary-ray throughput against thread count,
// and what accuracy costs in time (samples per pixel, resolution clipping).
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "bench/report/plot.h"
#include "bench/report/table.h"
#include "core/render.h"

namespace boxwood {

struct Report {
  std::string title;    // the plot's title
  std::string caption;  // what was measured, and how
  Table table;
  PlotSpec plot;
};

// What every report renders: a view of a scene at base settings.
struct BenchTarget {
  std::string source;  // as given on the command line, for captions
  const Scene* scene = nullptr;
  // The scene opened afresh, with an empty working set that keeps its
  // expansions or not: reports on expansion use one per render, so that no
  // render finds the work of the one before in the cache.
  std::function<Scene(bool keep_expansions)> reopen;
  View view;
  RenderSettings base;  // size, spp, lod, threads
  int repeats = 3;
  std::function<void(const std::string&)> log;  // progress lines, when set
};

// For each thread count: primary rays only (a copy of the scene with every
// effect off) and full shading, best of `repeats`, the thread counts
// interleaved within each repeat so that noise on the machine falls on all.
Report throughput_report(const BenchTarget& t, const std::vector<int>& threads);

// Samples per pixel against a reference with `reference_spp`.
Report spp_report(const BenchTarget& t, const std::vector<int>& spp, int reference_spp,
                  double threshold);

// Resolution clipping (--lod, in pixels) against a reference at `reference_lod`.
Report lod_report(const BenchTarget& t, const std::vector<double>& lod, double reference_lod,
                  double threshold);

// The subdivision tolerance of expanded surfaces (--tol, in pixels) against a
// reference at `reference_tol`; every render starts with an empty working set.
Report tol_report(const BenchTarget& t, const std::vector<double>& tol, double reference_tol,
                  double threshold);

// What keeping expansions is worth (the paper's object-space coherence): the
// view rendered keeping them in the working set, then throwing each away after
// its ray; the time of each, its expansions, and the share of the time spent
// inside expanders (subdivision) and outside them (search and shading).
Report coherence_report(const BenchTarget& t);

// The caption, then the table.
std::string report_markdown(const Report& r);

}  // namespace boxwood

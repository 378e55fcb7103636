// A report's plot: gnuplot, run as an external program on a generated script
// with the table's rows inline, draws a PNG.
#pragma once
#include <string>
#include <vector>

#include "bench/report/table.h"

namespace boxwood {

struct PlotSeries {
  std::string y;      // column key
  std::string title;  // legend entry
};

struct PlotSpec {
  std::string title, xlabel, ylabel;
  std::string x;  // column key
  std::vector<PlotSeries> series;
  // When set, each point of the first series is labelled "<label_prefix><value>"
  // with the value of this column (say, the rung of a ladder).
  std::string label, label_prefix;
  bool label_all = false;  // label the points of every series, not only the first's
  bool logx = false, logy = false;
  bool integer_xtics = false;  // one tic at each row's x (thread counts)
};

// The gnuplot script that draws `spec` from `table` into `png_path`.
std::string gnuplot_script(const Table& table, const PlotSpec& spec, const std::string& png_path);

// True when a `gnuplot` executable is on PATH.
bool have_gnuplot();
// Throws std::runtime_error, saying how to install it, when it is not.
void require_gnuplot();

// Runs gnuplot; writes the image atomically. Throws std::runtime_error when
// gnuplot is missing or fails.
void write_plot(const Table& table, const PlotSpec& spec, const std::string& png_path);

}  // namespace boxwood

// The numbers of a benchmark report as one table, written as Markdown (for the
// docs), CSV (for other tools) and, through bench_plot.h, a gnuplot image.
#pragma once
#include <string>
#include <vector>

namespace boxwood {

struct Column {
  std::string name;  // Markdown header, with its unit: "time (s)"
  std::string key;   // CSV header: "time_s"
  int decimals = 3;  // digits after the point in Markdown (CSV keeps full precision)
};

// A NaN cell is a value that does not apply: "–" in Markdown, empty in CSV.
struct Table {
  std::vector<Column> columns;
  std::vector<std::vector<double>> rows;

  // Throws std::invalid_argument when the row's width is not the table's.
  void add_row(std::vector<double> row);
  // The index of the column with this key; throws std::invalid_argument if none.
  size_t column(const std::string& key) const;
};

std::string markdown(const Table& t);
std::string csv(const Table& t);

}  // namespace boxwood

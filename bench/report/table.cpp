#include "bench/report/table.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

namespace boxwood {

namespace {

std::string format(double v, const char* spec, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, spec, decimals, v);
  return buf;
}

}  // namespace

void Table::add_row(std::vector<double> row) {
  if (row.size() != columns.size())
    throw std::invalid_argument("table row has " + std::to_string(row.size()) + " cells, not " +
                                std::to_string(columns.size()));
  rows.push_back(std::move(row));
}

size_t Table::column(const std::string& key) const {
  for (size_t i = 0; i < columns.size(); ++i)
    if (columns[i].key == key) return i;
  throw std::invalid_argument("table has no column '" + key + "'");
}

std::string markdown(const Table& t) {
  std::string out = "|", rule = "|";
  for (const Column& c : t.columns) {
    out.append(" ").append(c.name).append(" |");
    rule.append(" ---: |");
  }
  out.append("\n").append(rule).append("\n");
  for (const auto& row : t.rows) {
    out.append("|");
    for (size_t i = 0; i < row.size(); ++i)
      out.append(" ")
          .append(std::isnan(row[i]) ? "–" : format(row[i], "%.*f", t.columns[i].decimals))
          .append(" |");
    out.append("\n");
  }
  return out;
}

std::string csv(const Table& t) {
  std::string out;
  for (size_t i = 0; i < t.columns.size(); ++i) out.append(i ? "," : "").append(t.columns[i].key);
  out.append("\n");
  for (const auto& row : t.rows) {
    for (size_t i = 0; i < row.size(); ++i)
      out.append(i ? "," : "").append(std::isnan(row[i]) ? "" : format(row[i], "%.*g", 10));
    out.append("\n");
  }
  return out;
}

}  // namespace boxwood

#include "bench/report/plot.h"

#include "base/atomic_file.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace boxwood {

namespace {

// A gnuplot single-quoted string: a quote inside is doubled.
std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

std::string number(double v) {
  if (std::isnan(v)) return "NaN";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

}  // namespace

std::string gnuplot_script(const Table& table, const PlotSpec& spec, const std::string& png_path) {
  if (spec.series.empty()) throw std::invalid_argument("a plot needs at least one series");
  // gnuplot counts columns from 1.
  auto col = [&](const std::string& key) { return std::to_string(table.column(key) + 1); };
  std::string s;
  // Plain text in titles and labels: "city_tiles" is not a subscript.
  s += "set terminal pngcairo size 900,560 font 'sans,11' noenhanced\n";
  s += "set output " + quoted(png_path) + "\n";
  s += "set title " + quoted(spec.title) + "\n";
  s += "set xlabel " + quoted(spec.xlabel) + "\n";
  s += "set ylabel " + quoted(spec.ylabel) + "\n";
  s += "set grid\nset key outside bottom center horizontal\n";
  // Room for the labels right and above; linear axes start at zero, so that
  // ratios read true off the picture.
  s += spec.integer_xtics ? "set offsets graph 0.08, graph 0.08, graph 0.1, 0\n"
                          : "set offsets 0, graph 0.12, graph 0.1, 0\n";
  s += spec.logx ? "set logscale x\n" : spec.integer_xtics ? "" : "set xrange [0:*]\n";
  s += spec.logy ? "set logscale y\n" : "set yrange [0:*]\n";
  if (spec.integer_xtics) {
    s += "set xtics (";
    size_t x = table.column(spec.x);
    for (size_t i = 0; i < table.rows.size(); ++i)
      s.append(i ? ", " : "").append(number(table.rows[i][x]));
    s += ")\n";
  }
  s += "$data << EOD\n";
  for (const auto& row : table.rows) {
    for (size_t i = 0; i < row.size(); ++i) s.append(i ? " " : "").append(number(row[i]));
    s += "\n";
  }
  s += "EOD\nplot ";
  std::string x = col(spec.x);
  for (size_t i = 0; i < spec.series.size(); ++i)
    s.append(i ? ", \\\n     " : "") += "$data using " + x + ":" + col(spec.series[i].y) +
                                        " with linespoints lw 2 pt 7 ps 1.2 title " +
                                        quoted(spec.series[i].title);
  if (!spec.label.empty())
    for (size_t i = 0; i < (spec.label_all ? spec.series.size() : 1); ++i)
      s += ", \\\n     $data using " + x + ":" + col(spec.series[i].y) + ":(sprintf(" +
           quoted(spec.label_prefix + "%g") + ", $" + col(spec.label) +
           ")) with labels offset char 1,char 0.8 left notitle";
  return s + "\n";
}

bool have_gnuplot() {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/bin:/bin";
  size_t i = 0;
  for (;;) {
    size_t j = dirs.find(':', i);
    std::string dir = dirs.substr(i, j == std::string::npos ? std::string::npos : j - i);
    if (!dir.empty() && ::access((dir + "/gnuplot").c_str(), X_OK) == 0) return true;
    if (j == std::string::npos) return false;
    i = j + 1;
  }
}

void require_gnuplot() {
  if (!have_gnuplot())
    throw std::runtime_error(
        "--plot needs gnuplot, which is not on PATH (apt-get install "
        "gnuplot-nox, or run tools/setup.sh)");
}

void write_plot(const Table& table, const PlotSpec& spec, const std::string& png_path) {
  require_gnuplot();
  // gnuplot reads the script from a file, not a pipe: an early exit of
  // gnuplot then cannot kill us with SIGPIPE.
  AtomicFile png(png_path);
  AtomicFile script(png_path + ".gp");  // never committed: removed when done
  script.write(gnuplot_script(table, spec, png.temp_path()));
  std::string script_path = script.temp_path();
  char* argv[] = {const_cast<char*>("gnuplot"), script_path.data(), nullptr};
  pid_t pid = 0;
  int status = 0;
  bool ok = ::posix_spawnp(&pid, "gnuplot", nullptr, nullptr, argv, environ) == 0 &&
            ::waitpid(pid, &status, 0) == pid && WIFEXITED(status) && WEXITSTATUS(status) == 0;
  if (!ok) throw std::runtime_error(png_path + ": gnuplot failed to draw the plot");
  png.commit();
}

}  // namespace boxwood

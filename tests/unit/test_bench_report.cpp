// The bench code (tables, plots, ladders, reports) on tiny inputs, so the
// benchmarks in docs/BENCHMARKS.md cannot silently rot (the CLI: test_bench_cli).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "base/atomic_file.h"
#include "bench/report/ladder.h"
#include "bench/report/plot.h"
#include "bench/report/reports.h"
#include "bench/report/table.h"
#include "scenes/builtin.h"

namespace boxwood {

namespace {

Table two_columns() {
  Table t;
  t.columns = {{"spp", "spp", 0}, {"time (s)", "time_s", 3}};
  t.add_row({4, 0.12345});
  t.add_row({16, std::numeric_limits<double>::quiet_NaN()});
  return t;
}

// A render whose image is the value everywhere: its RMSE against value r is |v - r|.
// Its first 8·v pixels are covered.
RenderResult flat(double v) {
  RenderResult r;
  r.image = Image(4, 2);
  for (float& c : r.image.rgb) c = static_cast<float>(v);
  r.coverage.assign(8, 0.f);
  for (int p = 0; p < 8 && p < 8 * v; ++p) r.coverage[static_cast<size_t>(p)] = 1.f;
  r.counters.rays[0] = 8;
  return r;
}

LadderSpec knob(std::vector<double> values, double reference, int repeats) {
  LadderSpec spec;
  spec.parameter = {"knob", "knob", 2};
  spec.values = std::move(values);
  spec.reference = reference;
  spec.repeats = repeats;
  return spec;
}

// The ladder over flat() images, counting the renders.
std::vector<LadderRung> run_flat_ladder(const LadderSpec& spec, int* calls) {
  return run_ladder(spec, [calls](double v) {
    ++*calls;
    return flat(v);
  });
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "boxwood_bench_" + std::to_string(::getpid()) + "_" + name;
}

}  // namespace

TEST(BenchTable, WritesMarkdownAndCsv) {
  Table t = two_columns();
  EXPECT_EQ(markdown(t), "| spp | time (s) |\n| ---: | ---: |\n| 4 | 0.123 |\n| 16 | – |\n");
  EXPECT_EQ(csv(t), "spp,time_s\n4,0.12345\n16,\n");
  EXPECT_THROW(t.add_row({1}), std::invalid_argument);
  EXPECT_EQ(t.column("time_s"), 1u);
  EXPECT_THROW(t.column("rmse"), std::invalid_argument);
}

TEST(BenchTable, WritesFilesAndRefusesMissingFolders) {
  std::string path = temp_path("table.csv");
  write_file_atomically(path, "a,b\n");
  EXPECT_EQ(slurp(path), "a,b\n");
  EXPECT_NO_THROW(check_destination(path));
  EXPECT_THROW(check_destination("/nonexistent-folder/x.csv"), std::invalid_argument);
  EXPECT_THROW(write_file_atomically("/nonexistent-folder/x.csv", "x"), std::runtime_error);
  std::remove(path.c_str());
}

TEST(BenchLadder, ErrorsAreAgainstTheReferenceAndItIsRenderedOnce) {
  LadderSpec spec = knob({0.5, 0.25}, 1, 2);
  spec.threshold = 0.6;
  int calls = 0;
  auto rungs = run_flat_ladder(spec, &calls);
  EXPECT_EQ(calls, 6);  // 3 settings × 2 repeats
  ASSERT_EQ(rungs.size(), 3u);
  EXPECT_DOUBLE_EQ(rungs[0].rmse, 0.5);
  EXPECT_DOUBLE_EQ(rungs[1].rmse, 0.75);
  EXPECT_FALSE(rungs[0].reference);
  EXPECT_TRUE(rungs[2].reference);
  EXPECT_EQ(rungs[2].value, 1);
  EXPECT_EQ(rungs[2].rmse, 0);
  EXPECT_EQ(rungs[0].differing, 0);            // 0.5 is under the threshold
  EXPECT_EQ(rungs[1].differing, 1);            // 0.75 is over it, in every pixel
  EXPECT_DOUBLE_EQ(rungs[0].silhouette, 0.5);  // 4 of the reference's 8 covered pixels
  EXPECT_DOUBLE_EQ(rungs[1].silhouette, 0.75);
  EXPECT_EQ(rungs[2].silhouette, 0);
  EXPECT_EQ(rungs[0].rays, 8u);

  Table t = ladder_table(spec, rungs);
  ASSERT_EQ(t.rows.size(), 3u);
  EXPECT_DOUBLE_EQ(t.rows[2][t.column("time_ratio")], 1.0);
  EXPECT_DOUBLE_EQ(t.rows[1][t.column("differing_pct")], 100.0);
  EXPECT_DOUBLE_EQ(t.rows[1][t.column("silhouette_pct")], 75.0);
}

TEST(BenchLadder, SilhouetteCountsPixelsCoveredInOneRenderOnly) {
  // Covered means coverage >= 1/2; extra and missing pixels both count.
  std::vector<float> ref = {1, 1, 0.5f, 0, 0}, a = {1, 0.49f, 1, 1, 0};
  EXPECT_DOUBLE_EQ(silhouette_disagreement(a, ref), 2.0 / 3.0);
  EXPECT_EQ(silhouette_disagreement(ref, ref), 0);
  std::vector<float> empty = {0, 0};
  EXPECT_EQ(silhouette_disagreement(empty, empty), 0);
  EXPECT_EQ(silhouette_disagreement({1, 0}, empty), 1);
  EXPECT_THROW(silhouette_disagreement({1}, empty), std::invalid_argument);
}

TEST(BenchLadder, AReferenceAmongTheValuesIsNotRenderedAgain) {
  LadderSpec spec = knob({0, 2}, 0, 3);
  int calls = 0;
  auto rungs = run_flat_ladder(spec, &calls);
  EXPECT_EQ(calls, 6);
  ASSERT_EQ(rungs.size(), 2u);
  EXPECT_TRUE(rungs[0].reference);
  EXPECT_DOUBLE_EQ(rungs[1].rmse, 2.0);
}

TEST(BenchLadder, RepeatsThatDifferAreAnError) {
  int calls = 0;
  EXPECT_THROW(best_of(2, [&] { return flat(++calls); }), std::runtime_error);
  EXPECT_THROW(best_of(0, [] { return flat(0); }), std::invalid_argument);
}

TEST(BenchReports, LaddersAndThroughputOnATinyCity) {
  Scene scene = load_builtin("city");
  BenchTarget t;
  t.source = "builtin:city";
  t.scene = &scene;
  t.view = scene.views.front();
  t.base.width = 32;
  t.base.height = 24;
  t.repeats = 1;

  Report spp = spp_report(t, {1, 2}, 4, 0.01);
  ASSERT_EQ(spp.table.rows.size(), 3u);
  size_t rmse = spp.table.column("rmse");
  EXPECT_GT(spp.table.rows[0][rmse], 0);
  EXPECT_EQ(spp.table.rows[2][rmse], 0);  // the reference against itself
  EXPECT_NE(report_markdown(spp).find("reference: spp 4"), std::string::npos);

  Report lod = lod_report(t, {0, 4}, 0, 0.01);
  ASSERT_EQ(lod.table.rows.size(), 2u);
  EXPECT_EQ(lod.table.rows[0][lod.table.column("rmse")], 0);

  Report tp = throughput_report(t, {1, 2});
  ASSERT_EQ(tp.table.rows.size(), 2u);
  EXPECT_EQ(tp.table.rows[0][tp.table.column("primary_speedup")], 1);
  EXPECT_GT(tp.table.rows[1][tp.table.column("primary_mrays_s")], 0);
  EXPECT_GT(tp.table.rows[1][tp.table.column("full_cores")], 0);
  // Primary-only traces exactly one ray per pixel; the city's full shading more.
  EXPECT_NE(tp.caption.find("(768 rays: 768 primary)"), std::string::npos) << tp.caption;
}

TEST(BenchPlot, ScriptNamesTheColumnsAndGnuplotDrawsAPng) {
  Table t = two_columns();
  PlotSpec p;
  p.title = "it's a test";
  p.x = "spp";
  p.series = {{"time_s", "time"}};
  p.label = "spp";
  p.label_prefix = "spp ";
  std::string script = gnuplot_script(t, p, "/tmp/x.png");
  EXPECT_NE(script.find("using 1:2 with linespoints"), std::string::npos) << script;
  EXPECT_NE(script.find("'it''s a test'"), std::string::npos) << script;
  EXPECT_NE(script.find("16 NaN\n"), std::string::npos) << script;
  p.series = {{"rmse", "rmse"}};
  EXPECT_THROW(gnuplot_script(t, p, "/tmp/x.png"), std::invalid_argument);

  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed (tools/setup.sh installs it)";
  p.series = {{"time_s", "time"}};
  std::string png = temp_path("plot.png");
  write_plot(t, p, png);
  EXPECT_EQ(slurp(png).substr(0, 8), "\x89PNG\r\n\x1a\n");
  std::remove(png.c_str());
}

}  // namespace boxwood

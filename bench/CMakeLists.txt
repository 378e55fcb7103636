# The reports of `boxwood bench` (tables, plots, the accuracy ladders): a
# library, so that tests can run them.
add_library(boxwood_bench_report report/table.cpp report/plot.cpp report/ladder.cpp
  report/cache_analysis.cpp report/working_set_report.cpp
  report/reports.cpp)
boxwood_target(boxwood_bench_report)
target_link_libraries(boxwood_bench_report PUBLIC boxwood_core)

# The programs below race peers and time knobs; no test runs them, so the
# sanitizer builds leave them out (a sixth of their build time).
if(NOT BOXWOOD_BENCH_PROGRAMS)
  return()
endif()

# Micro-benchmarks (Google Benchmark). Built with the project so they cannot
# rot, never run by ctest: run build/bin/boxwood_micro by hand. The reports
# of docs/BENCHMARKS.md come from `boxwood bench` (bench/run_foundation.sh).
find_package(benchmark CONFIG QUIET)
if(benchmark_FOUND)
  add_executable(boxwood_micro micro_slab.cpp)
  boxwood_target(boxwood_micro)
  target_link_libraries(boxwood_micro PRIVATE boxwood_scenes benchmark::benchmark)
else()
  message(STATUS "Google Benchmark not found: bench/boxwood_micro is not built")
endif()

# The race against Embree: a benchmark-only dependency, so the rest
# of the build does not need it. Run by bench/run_mesh_race.sh.
find_package(embree 3 CONFIG QUIET)
if(embree_FOUND)
  add_executable(boxwood_mesh_race mesh_race.cpp race_meshes.cpp race_embree.cpp)
  boxwood_target(boxwood_mesh_race)
  target_link_libraries(boxwood_mesh_race PRIVATE boxwood_scenes embree CLI11::CLI11)
else()
  message(STATUS "Embree 3 not found: bench/boxwood_mesh_race is not built")
endif()

# Level-set error against time, run by bench/run_vdb.sh.
add_executable(boxwood_vdb_accuracy vdb_accuracy.cpp)
boxwood_target(boxwood_vdb_accuracy)
target_link_libraries(boxwood_vdb_accuracy PRIVATE boxwood_scenes boxwood_store CLI11::CLI11)

# The race against POV-Ray on the teapot's bicubic patches (docs/BENCHMARKS.md
# has its command); it runs the `povray` program (tools/setup.sh).
add_executable(boxwood_pov_race pov_race.cpp)
boxwood_target(boxwood_pov_race)
target_link_libraries(boxwood_pov_race PRIVATE boxwood_frontend boxwood_bench_report PNG::PNG
  CLI11::CLI11)

# The `boxwood` executable: main and one file per subcommand.
add_executable(boxwood main.cpp render.cpp merge.cpp info.cpp build.cpp serve.cpp bench.cpp)
boxwood_target(boxwood)
target_link_libraries(boxwood PRIVATE boxwood_frontend boxwood_imageio boxwood_service
  boxwood_bench_report CLI11::CLI11)

// boxwood: one binary, subcommands render, merge, info, build, serve, bench.
#include <malloc.h>

#include <cstdio>
#include <exception>
#include <string>

#include "cmd/commands.h"

int main(int argc, char** argv) {
  // One malloc arena: the blocks one thread's evictions free are then reused by
  // another's loads, so resident memory follows the working-set budget instead
  // of growing an arena per thread (docs/BENCHMARKS.md).
  mallopt(M_ARENA_MAX, 1);
  CLI::App app{"Boxwood: a streaming, out-of-core renderer of box hierarchies"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "boxwood 0.1");
  // A bad command line is one line on stderr, like every other error.
  app.failure_message([](const CLI::App*, const CLI::Error& e) {
    return std::string("boxwood: error: ") + e.what() + " (see --help)\n";
  });
  std::vector<std::pair<CLI::App*, boxwood::Command>> commands;
  auto render = boxwood::add_render_command(app);
  auto info = boxwood::add_info_command(app);
  commands = {{app.get_subcommand("render"), render}, {app.get_subcommand("info"), info}};
  auto merge = boxwood::add_merge_command(app);
  commands.emplace_back(app.get_subcommand("merge"), merge);
  auto build = boxwood::add_build_command(app);
  commands.emplace_back(app.get_subcommand("build"), build);
  auto bench = boxwood::add_bench_command(app);
  commands.emplace_back(app.get_subcommand("bench"), bench);
  auto serve = boxwood::add_serve_command(app);
  commands.emplace_back(app.get_subcommand("serve"), serve);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    for (auto& [sub, run] : commands)
      if (sub->parsed()) return run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "boxwood: error: %s\n", e.what());
    return 1;
  }
  return 2;
}

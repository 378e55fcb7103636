// boxwood: one binary, subcommands render, info (and build, serve, bench).
#include <cstdio>
#include <exception>

#include "server/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"Boxwood: a streaming, out-of-core renderer of box hierarchies"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "boxwood 0.1");
  std::vector<std::pair<CLI::App*, boxwood::Command>> commands;
  auto render = boxwood::add_render_command(app);
  auto info = boxwood::add_info_command(app);
  commands = {{app.get_subcommand("render"), render}, {app.get_subcommand("info"), info}};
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

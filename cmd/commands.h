// The subcommands of `boxwood`; each registers its flags and runs.
#pragma once
#include <CLI/CLI.hpp>
#include <functional>

namespace boxwood {

using Command = std::function<int()>;

Command add_render_command(CLI::App& app);
Command add_merge_command(CLI::App& app);
Command add_info_command(CLI::App& app);
Command add_build_command(CLI::App& app);
Command add_bench_command(CLI::App& app);
Command add_serve_command(CLI::App& app);

}  // namespace boxwood

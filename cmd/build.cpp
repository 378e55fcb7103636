// boxwood build SOURCE -o STORE.db: a scene file or builtin:NAME into a node
// store, streamed and atomic (store/build_store.h).
#include <chrono>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "cmd/commands.h"
#include "frontend/source.h"
#include "store/build_store.h"

namespace boxwood {

namespace {

struct BuildArgs {
  std::string source, output;
  double cluster_kb = 32;
};

int run_build(const BuildArgs& a) {
  if (!(a.cluster_kb >= 1 && a.cluster_kb <= 65536))
    throw std::invalid_argument("--cluster-kb must be from 1 to 65536");
  if (a.source.rfind("builtin:", 0) != 0 && is_sqlite_file(a.source))
    throw std::invalid_argument(a.source +
                                ": is a store already (build takes a scene file or builtin:NAME)");
  StoreWriteOptions o;
  o.cluster_target_bytes = static_cast<uint64_t>(a.cluster_kb * 1024);
  auto start = std::chrono::steady_clock::now();
  BuildResult r = build_store(
      a.output, [&](GraphSink& sink) { return load_scene_source(a.source, &sink); }, o);
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("wrote %s: %llu nodes in %llu clusters, %.1f MB, %llu terminals instanced, %.2f s\n",
              a.output.c_str(), static_cast<unsigned long long>(r.layout.nodes),
              static_cast<unsigned long long>(r.layout.clusters),
              static_cast<double>(r.file_bytes) / 1048576.0,
              static_cast<unsigned long long>(r.counts.terminal_instanced), s);
  return 0;
}

}  // namespace

Command add_build_command(CLI::App& app) {
  auto a = std::make_shared<BuildArgs>();
  CLI::App* c = app.add_subcommand("build", "Build a node store from a scene file or builtin:NAME");
  c->add_option("source", a->source, "Scene file (.json) or builtin:NAME")->required();
  c->add_option("-o,--output", a->output, "The store to write (replaced atomically)")->required();
  c->add_option("--cluster-kb", a->cluster_kb, "Target size of a cluster of nodes, KiB")
      ->capture_default_str();
  return [a] { return run_build(*a); };
}

}  // namespace boxwood

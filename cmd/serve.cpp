// boxwood serve: the tile service, the viewer and the structure editor.
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "cmd/commands.h"
#include "frontend/parse_values.h"
#include "scenes/builtin.h"
#include "service/http_service.h"
#include "store/working_set.h"

namespace boxwood {

namespace {

bool valid_replica_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == ':' ||
         c == '-';
}

struct ServeArgs {
  std::vector<std::string> sources;
  std::string host = "127.0.0.1", token_file, replica;
  int port = 8080;
  double cache_mb = kDefaultCacheMB, tile_cache_mb = 64;  // as given; in bytes in options
  ServeOptions options;
};

// The token is the file's first line: 16 to 256 visible ASCII characters.
std::string read_token(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("--token-file: cannot read " + path);
  std::string token;
  std::getline(in, token);
  while (!token.empty() && (token.back() == '\r' || token.back() == ' ')) token.pop_back();
  if (token.size() < 16 || token.size() > 256)
    throw std::invalid_argument("--token-file: the token must be 16 to 256 characters");
  for (char c : token)
    if (c <= ' ' || c > '~')
      throw std::invalid_argument("--token-file: the token must be visible ASCII characters");
  return token;
}

// This machine's name, as a header value may hold it.
std::string host_name() {
  char h[256] = {};
  if (::gethostname(h, sizeof h - 1) != 0) return "host";
  std::string name = h;
  for (char& c : name)
    if (!valid_replica_char(c)) c = '-';
  return name.empty() ? "host" : name;
}

void check(ServeArgs& a) {
  ServeLimits& l = a.options.limits;
  const std::string& r = a.replica;
  if (r.size() > 64 || !std::all_of(r.begin(), r.end(), valid_replica_char))
    throw std::invalid_argument("--replica must be at most 64 of A-Z a-z 0-9 . _ : -");
  a.options.cache.budget_bytes = megabytes("--cache-mb", a.cache_mb, /*positive=*/true);
  l.tile_cache_bytes = megabytes("--tile-cache-mb", a.tile_cache_mb);
  if (a.port < 0 || a.port > 65535) throw std::invalid_argument("--port must be from 0 to 65535");
  if (l.max_renders < 1 || l.max_renders > 256)
    throw std::invalid_argument("--max-renders must be from 1 to 256");
  if (l.max_queued < 0 || l.max_queued > 4096)
    throw std::invalid_argument("--max-queue must be from 0 to 4096");
  if (!(l.render_deadline_s > 0 && l.render_deadline_s <= 3600))
    throw std::invalid_argument("--deadline must be in (0, 3600] seconds");
  if (l.http_threads < 2 || l.http_threads > 1024)
    throw std::invalid_argument("--http-threads must be from 2 to 1024");
  if (!(l.head_deadline_s > 0 && l.head_deadline_s <= 3600))
    throw std::invalid_argument("--head-deadline must be in (0, 3600] seconds");
  if (l.max_client_connections < 1 || l.max_client_connections > 65536)
    throw std::invalid_argument("--max-client-connections must be from 1 to 65536");
  if (a.options.tile_spp < 1 || a.options.tile_spp > l.max_spp)
    throw std::invalid_argument("--tile-spp must be from 1 to " + std::to_string(l.max_spp));
  if (!(a.options.tile_lod_px >= 0 && a.options.tile_lod_px <= 1e6))
    throw std::invalid_argument("--lod must be from 0 to 1e6");
}

int run_serve(ServeArgs a) {
  check(a);
  if (!a.token_file.empty()) a.options.token = read_token(a.token_file);
  // SIGINT and SIGTERM stop the server from a thread of their own; every
  // thread started from here on inherits the blocked mask.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  ::signal(SIGPIPE, SIG_IGN);

  SceneRegistry registry;
  if (a.sources.empty())
    for (const std::string& name : builtin_names()) a.sources.push_back("builtin:" + name);
  for (const std::string& s : a.sources) registry.add(s, a.options.cache);

  ServiceState state(registry, a.options);
  httplib::Server server;
  configure_server(server, state);
  state.guard.install();
  int port = a.port == 0 ? server.bind_to_any_port(a.host)
                         : (server.bind_to_port(a.host, a.port) ? a.port : -1);
  if (port < 0)
    throw std::runtime_error("cannot listen on " + a.host + ":" + std::to_string(a.port));
  name_replica(server, a.replica.empty() ? host_name() + ":" + std::to_string(port) : a.replica);

  std::atomic<bool> finished{false};
  std::thread stopper([&] {
    int sig = 0;
    sigwait(&stop_signals, &sig);
    // A signal just before listening began must still stop it.
    for (int i = 0; i < 500 && !finished && !server.is_running(); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    server.stop();
  });
  std::string names;
  for (const auto& s : registry.all()) names += (names.empty() ? "" : ", ") + s->name;
  std::printf("boxwood serve: listening on http://%s:%d (scenes: %s; editor %s)\n", a.host.c_str(),
              port, names.c_str(), a.options.token.empty() ? "off" : "on");
  std::fflush(stdout);
  bool ok = server.listen_after_bind();
  // Wake the stopper if the server ended on its own.
  finished = true;
  pthread_kill(stopper.native_handle(), SIGTERM);
  stopper.join();
  if (!ok) throw std::runtime_error("the server stopped on an error");
  return 0;
}

}  // namespace

Command add_serve_command(CLI::App& app) {
  auto a = std::make_shared<ServeArgs>();
  ServeLimits& l = a->options.limits;
  CLI::App* c = app.add_subcommand(
      "serve",
      "Serve scenes over HTTP: a tile pyramid per view, renders of any view, the viewer at /, and "
      "the structure editor (with --token-file). Binds to 127.0.0.1 unless told otherwise.");
  c->add_option("source", a->sources,
                "Scenes: files, stores or builtin:NAME, each optionally NAME=SOURCE (default: "
                "every built-in scene)");
  c->add_option("--host", a->host, "Address to bind")->capture_default_str();
  c->add_option("--port", a->port, "Port (0: any free one, printed at start)")
      ->capture_default_str();
  c->add_option("--cache-mb", a->cache_mb,
                "Working-set budget of each scene, MB (more than 0; see docs/SERVE.md for the "
                "service's whole memory)")
      ->capture_default_str();
  c->add_option("--tile-cache-mb", a->tile_cache_mb, "Budget of the encoded-tile cache, MB")
      ->capture_default_str();
  c->add_option("--token-file", a->token_file,
                "File whose first line is the editor's bearer token (without it editing is off)");
  c->add_option("--max-renders", l.max_renders, "Renders run at once")->capture_default_str();
  c->add_option("--max-queue", l.max_queued, "Renders waiting; beyond that 503 with Retry-After")
      ->capture_default_str();
  c->add_option("--deadline", l.render_deadline_s, "Seconds a request may wait and render")
      ->capture_default_str();
  c->add_option("--http-threads", l.http_threads, "Connection worker threads")
      ->capture_default_str();
  c->add_option("--head-deadline", l.head_deadline_s,
                "Seconds a connection has to send each request head (from its accept or its "
                "previous answer)")
      ->capture_default_str();
  c->add_option("--max-client-connections", l.max_client_connections,
                "Open connections one client address may hold; more are 429 at once")
      ->capture_default_str();
  c->add_option("--tile-spp", a->options.tile_spp, "Samples per pixel of tiles")
      ->capture_default_str();
  c->add_option("--lod", a->options.tile_lod_px, "Resolution clipping of tiles, pixels (0: exact)")
      ->capture_default_str();
  c->add_option("--replica", a->replica,
                "This server's name in the X-Boxwood-Replica header of every answer (default: "
                "HOSTNAME:PORT)");
  c->add_option("--leaflet-dir", a->options.leaflet_dir, "Where libjs-leaflet's files are")
      ->capture_default_str();
  c->add_option("--chartjs-dir", a->options.chartjs_dir, "Where libjs-chart.js's files are")
      ->capture_default_str();
  c->footer("Limits: request bodies " + std::to_string(l.max_body_bytes) + " bytes, images " +
            std::to_string(l.max_image_side) + " px a side and " +
            std::to_string(l.max_image_pixels) + " px, spp " + std::to_string(l.max_spp) +
            ", zoom " + std::to_string(l.max_zoom) +
            ". Tile z/x/y of a view is `boxwood render --size 256x256 --window N,N,256x,256y` with "
            "N = 256*2^z.");
  return [a] { return run_serve(*a); };
}

}  // namespace boxwood

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <memory>
#include <stdexcept>

#include "core/render.h"
#include "server/cli_parse.h"
#include "server/commands.h"
#include "server/image_io.h"
#include "server/source.h"
#include "server/stats_json.h"

namespace boxwood {

namespace {

struct RenderArgs {
  std::string source, output, view, eye, look, up, size = "640x480", stats, tiles;
  double fov = 0, lod = 0, tol = 0.5, cache_mb = 0;
  int spp = 1, threads = 0;
};

void check_writable(const std::string& path) {
  if (!supported_image_path(path))
    throw std::invalid_argument(path + ": unsupported image type (use .png, .jpg, .exr or .tif)");
  std::string dir = path.find('/') == std::string::npos ? "." : path.substr(0, path.rfind('/'));
  if (dir.empty()) dir = "/";
  if (::access(dir.c_str(), W_OK) != 0)
    throw std::invalid_argument(path + ": the folder does not exist or is not writable");
}

View pick_view(const Scene& scene, const RenderArgs& a) {
  bool custom = !a.eye.empty() || !a.look.empty() || !a.up.empty() || a.fov != 0;
  if (custom && !a.view.empty()) throw std::invalid_argument("--view and --eye/--look/--fov exclude each other");
  View v = scene.views.front();
  if (!a.view.empty()) {
    bool found = false;
    std::string names;
    for (const View& sv : scene.views) {
      names += (names.empty() ? "" : ", ") + sv.name;
      if (sv.name == a.view) {
        v = sv;
        found = true;
      }
    }
    if (!found) throw std::invalid_argument("--view: no view '" + a.view + "' (have: " + names + ")");
  }
  if (custom) {
    v.name = "custom";
    if (!a.eye.empty()) v.eye = parse_vec3("--eye", a.eye);
    if (!a.look.empty()) v.look = parse_vec3("--look", a.look);
    if (!a.up.empty()) v.up = parse_vec3("--up", a.up);
    if (a.fov != 0) v.fov = a.fov;
  }
  return v;
}

void progress_bar(int done, int total) {
  const int width = 40;
  int filled = total ? done * width / total : width;
  std::fprintf(stderr, "\r[%.*s%*s] %3d%%", filled, "########################################",
               width - filled, "", total ? done * 100 / total : 100);
  if (done == total) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

int run_render(const RenderArgs& a) {
  Size2 size = parse_size("--size", a.size);
  if (a.spp < 1 || a.spp > 65536) throw std::invalid_argument("--spp must be from 1 to 65536");
  if (a.fov != 0 && !(a.fov > 0 && a.fov < 180))
    throw std::invalid_argument("--fov must be in (0, 180) degrees");
  if (a.lod < 0) throw std::invalid_argument("--lod must be >= 0");
  if (a.tol <= 0) throw std::invalid_argument("--tol must be > 0");
  if (a.cache_mb < 0) throw std::invalid_argument("--cache-mb must be >= 0");
  if (a.threads < 0) throw std::invalid_argument("--threads must be >= 0");
  Shard shard = a.tiles.empty() ? Shard{} : parse_shard("--tiles", a.tiles);
  check_writable(a.output);

  Scene scene = open_source(a.source, SourceOptions{a.cache_mb});
  View view = pick_view(scene, a);

  RenderSettings s;
  s.width = size.w;
  s.height = size.h;
  s.spp = a.spp;
  s.lod_px = a.lod;
  s.threads = a.threads;
  s.shard = shard.index;
  s.shards = shard.count;
  if (::isatty(STDERR_FILENO)) s.progress = progress_bar;
  RenderResult r = render(scene, view, s);
  write_image(r.image, a.output);
  if (!a.stats.empty()) {
    std::ofstream out(a.stats);
    out << stats_json(scene, r, s).dump(2) << "\n";
    if (!out) throw std::runtime_error(a.stats + ": cannot write the stats file");
  }
  return 0;
}

}  // namespace

Command add_render_command(CLI::App& app) {
  auto a = std::make_shared<RenderArgs>();
  CLI::App* c = app.add_subcommand("render", "Render a view of a scene to an image");
  c->add_option("source", a->source, "Scene file, store, or builtin:NAME")->required();
  c->add_option("-o,--output", a->output, "Output image (.png, .jpg, .exr, .tif)")->required();
  c->add_option("--view", a->view, "Named view of the scene (default: its first)");
  c->add_option("--eye", a->eye, "Camera position X,Y,Z");
  c->add_option("--look", a->look, "Point looked at X,Y,Z");
  c->add_option("--up", a->up, "Up direction X,Y,Z");
  c->add_option("--fov", a->fov, "Full horizontal field of view, degrees (0, 180)");
  c->add_option("--size", a->size, "Image size WxH")->capture_default_str();
  c->add_option("--spp", a->spp, "Samples per pixel")->capture_default_str();
  c->add_option("--lod", a->lod, "Resolution clipping: stop at nodes under this many pixels")
      ->capture_default_str();
  c->add_option("--tol", a->tol, "Subdivision tolerance of expanded surfaces, pixels")
      ->capture_default_str();
  c->add_option("--cache-mb", a->cache_mb, "Working-set budget for stores, MB (0: unlimited)");
  c->add_option("--threads", a->threads, "Worker threads (0: all cores)");
  c->add_option("--stats", a->stats, "Write the render's stats JSON here");
  c->add_option("--tiles", a->tiles, "Render only shard I of N (tile index % N == I)");
  return [a] { return run_render(*a); };
}

}  // namespace boxwood

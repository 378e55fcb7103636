#include <unistd.h>

#include <charconv>
#include <cstdio>
#include <fstream>
#include <memory>
#include <stdexcept>

#include "base/atomic_file.h"
#include "base/fingerprint.h"
#include "base/huge_heap.h"
#include "cmd/commands.h"
#include "core/render.h"
#include "frontend/band_render.h"
#include "frontend/parse_values.h"
#include "frontend/render_request.h"
#include "frontend/source.h"
#include "frontend/stats_json.h"
#include "imageio/image_io.h"
#include "imageio/image_writer.h"
#include "imageio/shard_file.h"
#include "store/access_trace_file.h"
#include "store/working_set.h"

namespace boxwood {

namespace {

struct RenderArgs {
  std::string source, output, view, eye, look, up, size = "640x480", stats, tiles, window, trace;
  double fov = 0, lod = 0, tol = 0.5, cache_mb = kDefaultCacheMB, band_mb = 256;
  bool fov_given = false;  // --fov 0 is a bad value, not "no --fov"
  bool discard_expansions = false;
  std::string order = "tiles";
  int spp = 1, threads = 0;
};

// A shard only needs its folder; the image needs its encoder too.
void check_writable(const std::string& path, bool shard) {
  if (!supported_image_path(path))
    throw std::invalid_argument(path + ": unsupported image type (use .png, .jpg, .exr or .tif)");
  check_destination(path);
  if (!shard) prepare_image_output(path);
}

// What a shard's pixels depend on, from the command line alone (so a finished
// shard is recognised without opening the scene): the source and its file,
// the view and image flags, and the binary. Equivalent spellings of one view
// are different jobs, which only costs a render.
uint64_t job_of(const RenderArgs& a) {
  Fingerprint f;
  f.add(std::string_view("boxwood-render-1")).add(a.source).add_file(a.source);
  f.add_file("/proc/self/exe");
  for (const std::string* s : {&a.view, &a.eye, &a.look, &a.up, &a.size, &a.window}) f.add(*s);
  f.add(a.fov_given ? a.fov : -1.0).add(a.lod).add(a.tol).add(static_cast<uint64_t>(a.spp));
  return f.value();
}

View pick_view(const Scene& scene, const RenderArgs& a) {
  ViewChoice c;
  if (!a.eye.empty()) c.eye = parse_vec3("--eye", a.eye);
  if (!a.look.empty()) c.look = parse_vec3("--look", a.look);
  if (!a.up.empty()) c.up = parse_vec3("--up", a.up);
  if (a.fov_given) c.fov = a.fov;
  if (c.custom() && !a.view.empty())
    throw std::invalid_argument("--view and --eye/--look/--fov exclude each other");
  c.name = a.view;
  try {
    return resolve_view(scene, c);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--view: ") + e.what());
  }
}

// "FULLW,FULLH,X0,Y0": the image is a window of a larger virtual one.
ImageWindow parse_window(const std::string& v) {
  std::vector<int64_t> n;
  size_t i = 0;
  for (int k = 0; k < 4; ++k) {
    size_t j = k < 3 ? v.find(',', i) : v.size();
    std::string part = j == std::string::npos ? "" : v.substr(i, j - i);
    int64_t x = 0;
    auto [p, ec] = std::from_chars(part.data(), part.data() + part.size(), x);
    if (part.empty() || ec != std::errc() || p != part.data() + part.size() || x < 0)
      throw std::invalid_argument("--window: '" + v + "' is not FULLW,FULLH,X0,Y0 (integers >= 0)");
    n.push_back(x);
    i = j + 1;
  }
  return {n[0], n[1], n[2], n[3]};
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
  // A render is one process that only grows: its image and blocks on huge
  // pages (base/huge_heap.h).
  reserve_huge_heap(size_t{512} << 20);
  Size2 size = parse_size("--size", a.size);
  if (a.spp < 1 || a.spp > 65536) throw std::invalid_argument("--spp must be from 1 to 65536");
  if (a.fov_given && !(a.fov > 0 && a.fov < 180))
    throw std::invalid_argument("--fov must be in (0, 180) degrees");
  if (a.lod < 0) throw std::invalid_argument("--lod must be >= 0");
  if (a.tol <= 0) throw std::invalid_argument("--tol must be > 0");
  if (a.threads < 0) throw std::invalid_argument("--threads must be >= 0");
  TileSubset tiles = a.tiles.empty() ? TileSubset{} : parse_tile_subset("--tiles", a.tiles);
  const bool sharded = tiles.count > 1;
  const bool scattered = a.order == "scattered";
  if (sharded && scattered)
    throw std::invalid_argument("--order scattered renders whole images only (not with --tiles)");
  uint64_t band_bytes = megabytes("--band-mb", a.band_mb);
  if (band_bytes == 0) throw std::invalid_argument("--band-mb must be more than 0");
  WorkingSetOptions cache{.budget_bytes = megabytes("--cache-mb", a.cache_mb, /*positive=*/true),
                          .keep_expansions = !a.discard_expansions};
  check_writable(a.output, sharded);

  // A re-submitted job renders only the shards that are not done.
  ShardHeader shard{size.w, size.h, tiles.index, tiles.count, sharded ? job_of(a) : 0};
  if (sharded) {
    std::string path = shard_path(a.output, tiles.index, tiles.count), why;
    ShardState state = shard_state(path, shard, &why);
    if (state == ShardState::Complete) {
      std::fprintf(stderr, "boxwood render: %s is complete; not rendering it again\n",
                   path.c_str());
      return 0;
    }
    if (state != ShardState::Missing)
      std::fprintf(stderr, "boxwood render: %s is %s; rendering it again\n", path.c_str(),
                   why.c_str());
  }

  Scene scene = open_source(a.source, cache);
  View view = pick_view(scene, a);

  ImageRequest request;
  request.width = size.w;
  request.height = size.h;
  if (!a.window.empty()) request.window = parse_window(a.window);
  request.spp = a.spp;
  request.lod_px = a.lod;
  request.tol_px = a.tol;
  request.threads = a.threads;
  RenderSettings s;
  try {
    s = render_settings(request);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--window: ") + e.what());
  }
  s.tiles = tiles;
  s.scattered = scattered;
  if (::isatty(STDERR_FILENO)) s.progress = progress_bar;
  AccessTrace trace;
  if (!a.trace.empty()) {
    check_destination(a.trace);
    s.trace = &trace;
  }
  // Scattered pixels span the whole image, and a trace is of one render: one band.
  const int rows = scattered || s.trace ? s.height : band_rows(s.width, s.height, band_bytes);
  RenderResult r;
  if (sharded) {
    ShardWriter out(a.output, shard);
    r = render_in_bands(scene, view, s, rows,
                        [&](const RenderResult& band, int y0) { out.write_band(band.image, y0); });
    out.finish();
  } else {
    ImageWriter out(a.output, s.width, s.height);
    r = render_in_bands(scene, view, s, rows,
                        [&](const RenderResult& band, int) { out.write_rows(band.image); });
    out.finish();
  }
  if (!a.trace.empty())
    write_access_trace(a.trace, {static_cast<uint64_t>(s.width) * s.height, trace.accesses()});
  if (!a.stats.empty()) write_file_atomically(a.stats, stats_json(scene, r, s).dump(2) + "\n");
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
  CLI::Option* fov =
      c->add_option("--fov", a->fov, "Full horizontal field of view, degrees (0, 180)");
  c->add_option("--size", a->size, "Image size WxH")->capture_default_str();
  c->add_option("--spp", a->spp, "Samples per pixel")->capture_default_str();
  c->add_option("--lod", a->lod, "Resolution clipping: stop at nodes under this many pixels")
      ->capture_default_str();
  c->add_option("--tol", a->tol, "Subdivision tolerance of expanded surfaces, pixels")
      ->capture_default_str();
  c->add_option("--cache-mb", a->cache_mb,
                "Working-set budget, MB (more than 0: every render is under one)")
      ->capture_default_str();
  c->add_flag("--discard-expansions", a->discard_expansions,
              "Re-expand procedural surfaces for every ray (measures coherence)");
  c->add_option("--threads", a->threads, "Worker threads (0: all cores)");
  c->add_option("--stats", a->stats, "Write the render's stats JSON here");
  c->add_option("--trace-accesses", a->trace,
                "Write the working set's accesses, pixel by pixel, here (docs/TRACE.md)");
  c->add_option("--tiles", a->tiles,
                "Render only shard I of N (the 32x32 tiles t with t % N == I) into "
                "OUTPUT.shard-I-of-N; skipped if that is complete; `boxwood merge` joins them");
  c->add_option("--band-mb", a->band_mb,
                "Pixels held at once, MB: a larger image is rendered and written in bands of rows")
      ->capture_default_str();
  c->add_option("--order", a->order, "Pixel order: tiles, or scattered (defeats coherence)")
      ->check(CLI::IsMember({"tiles", "scattered"}))
      ->capture_default_str();
  c->add_option("--window", a->window,
                "FULLW,FULLH,X0,Y0: render the --size window at (X0, Y0) of a FULLWxFULLH image "
                "(tile z/x/y of `serve` is --size 256x256 --window N,N,256x,256y, N = 256*2^z)");
  return [a, fov] {
    a->fov_given = fov->count() > 0;
    return run_render(*a);
  };
}

}  // namespace boxwood

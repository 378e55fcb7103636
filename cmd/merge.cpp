// boxwood merge: the shards of a split render (`render --tiles I/N`) joined
// into the image, a row of tiles at a time; bit for bit the image one render
// would have written.
#include <sys/resource.h>

#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "base/atomic_file.h"
#include "cmd/commands.h"
#include "core/render.h"
#include "imageio/image_io.h"
#include "imageio/image_writer.h"
#include "imageio/shard_file.h"

namespace boxwood {

namespace {

struct MergeArgs {
  std::string output;
  int shards = 0;
  bool remove = false;
};

// Every shard is read at once: allow as many open files as the system lets us.
void allow_open_files(int wanted) {
  rlimit r{};
  if (::getrlimit(RLIMIT_NOFILE, &r) != 0 || r.rlim_cur >= static_cast<rlim_t>(wanted)) return;
  r.rlim_cur = std::min(r.rlim_max, static_cast<rlim_t>(wanted));
  ::setrlimit(RLIMIT_NOFILE, &r);
}

// The shards' common header (from the first that has one), after checking
// that every one is there, complete and of the same render.
ShardHeader check_shards(const std::string& output, int count) {
  ShardHeader want;
  bool found = false;
  for (int i = 0; i < count && !found; ++i) {
    try {
      want = read_shard_header(shard_path(output, i, count));
      found = true;
    } catch (const std::runtime_error&) {
    }
  }
  if (!found)
    throw std::runtime_error("no shard of " + output + " found (they are " +
                             shard_path(output, 0, count) + " and on)");
  std::string bad;
  int missing = 0;
  for (int i = 0; i < count; ++i) {
    want.index = i;
    std::string why;
    if (shard_state(shard_path(output, i, count), want, &why) == ShardState::Complete) continue;
    if (++missing <= 8) bad += (bad.empty() ? "" : ", ") + std::to_string(i) + " " + why;
  }
  if (missing)
    throw std::runtime_error(std::to_string(missing) + " of " + std::to_string(count) +
                             " shards of " + output + " are not complete (" + bad +
                             (missing > 8 ? ", ..." : "") + "): render them again with --tiles I/" +
                             std::to_string(count));
  return want;
}

int run_merge(const MergeArgs& a) {
  if (a.shards < 1 || a.shards > 1 << 20)
    throw std::invalid_argument("--shards must be from 1 to 1048576");
  if (!supported_image_path(a.output))
    throw std::invalid_argument(a.output +
                                ": unsupported image type (use .png, .jpg, .exr or .tif)");
  check_destination(a.output);
  prepare_image_output(a.output);
  ShardHeader h = check_shards(a.output, a.shards);
  allow_open_files(a.shards + 64);
  std::vector<std::unique_ptr<ShardReader>> shards;
  for (int i = 0; i < a.shards; ++i) {
    h.index = i;
    shards.push_back(std::make_unique<ShardReader>(shard_path(a.output, i, a.shards), h));
  }
  const int tiles_x = (h.width + kTileSize - 1) / kTileSize;
  ImageWriter out(a.output, h.width, h.height);
  for (int y0 = 0; y0 < h.height; y0 += kTileSize) {
    Image band(h.width, std::min(kTileSize, h.height - y0));
    for (int tx = 0; tx < tiles_x; ++tx) {
      const int64_t t = int64_t{y0 / kTileSize} * tiles_x + tx;
      const int x0 = tx * kTileSize;
      shards[static_cast<size_t>(t % a.shards)]->read_tile(
          static_cast<uint32_t>(t), band, x0, std::min(kTileSize, h.width - x0), band.height);
    }
    out.write_rows(band);
  }
  out.finish();
  if (a.remove)
    for (int i = 0; i < a.shards; ++i) std::remove(shard_path(a.output, i, a.shards).c_str());
  return 0;
}

}  // namespace

Command add_merge_command(CLI::App& app) {
  auto a = std::make_shared<MergeArgs>();
  CLI::App* c = app.add_subcommand(
      "merge",
      "Join the shards of a split render (`render ... -o OUTPUT --tiles I/N` for every I) into "
      "OUTPUT: bit for bit the image one render writes");
  c->add_option("output", a->output, "The image (.png, .jpg, .exr, .tif); its shards are beside it")
      ->required();
  c->add_option("--shards", a->shards, "N, the number of shards")->required();
  c->add_flag("--remove-shards", a->remove, "Delete the shards once the image is written");
  return [a] { return run_merge(*a); };
}

}  // namespace boxwood

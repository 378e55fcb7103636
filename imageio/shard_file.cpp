#include "imageio/shard_file.h"

#include <zlib.h>

#include <bit>
#include <cinttypes>
#include <cstring>
#include <stdexcept>

#include "base/atomic_file.h"
#include "core/render.h"

namespace boxwood {

static_assert(std::endian::native == std::endian::little,
              "shard files store floats and integers little-endian, as this machine does");

namespace {

constexpr uint32_t kEndMarker = 0xFFFFFFFFu;
constexpr char kEnd[] = "END\n";

int tiles_across(int pixels) {
  return (pixels + kTileSize - 1) / kTileSize;
}

// How many of the image's tiles belong to shard h.index.
uint32_t own_tiles(const ShardHeader& h) {
  int64_t total = int64_t{tiles_across(h.width)} * tiles_across(h.height);
  return total <= h.index ? 0 : static_cast<uint32_t>((total - h.index + h.count - 1) / h.count);
}

std::string header_line(const ShardHeader& h) {
  char line[160];
  std::snprintf(line, sizeof line,
                "BOXWOOD-SHARD 1 width=%d height=%d tile=%d index=%d count=%d job=%016" PRIx64 "\n",
                h.width, h.height, kTileSize, h.index, h.count, h.job);
  return line;
}

// The header of an open file, or false when it has none.
bool parse_header(std::FILE* f, ShardHeader* h) {
  char line[160] = {};
  if (!std::fgets(line, sizeof line, f)) return false;
  int tile = 0;
  uint64_t job = 0;
  int used = 0;
  if (std::sscanf(line,
                  "BOXWOOD-SHARD 1 width=%d height=%d tile=%d index=%d count=%d job=%16" SCNx64
                  "\n%n",
                  &h->width, &h->height, &tile, &h->index, &h->count, &job, &used) != 6 ||
      used == 0 || tile != kTileSize || h->width < 1 || h->height < 1 || h->count < 1 ||
      h->index < 0 || h->index >= h->count)
    return false;
  h->job = job;
  return true;
}

uint32_t get_u32(const unsigned char* p) {
  uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

}  // namespace

std::string shard_path(const std::string& output, int index, int count) {
  return output + ".shard-" + std::to_string(index) + "-of-" + std::to_string(count);
}

ShardState shard_state(const std::string& path, const ShardHeader& want, std::string* why) {
  auto say = [&](ShardState s, const std::string& text) {
    if (why) *why = text;
    return s;
  };
  FileHandle f = open_file(path, "rb");
  if (!f) return say(ShardState::Missing, "missing");
  ShardHeader h;
  if (!parse_header(f.get(), &h)) return say(ShardState::Damaged, "not a shard file");
  if (h.width != want.width || h.height != want.height || h.index != want.index ||
      h.count != want.count)
    return say(ShardState::OtherJob, "a shard of another image size or split");
  if (h.job != want.job) return say(ShardState::OtherJob, "a shard of another render");
  unsigned char end[12];
  if (std::fseek(f.get(), -12, SEEK_END) != 0 || std::fread(end, 1, 12, f.get()) != 12 ||
      get_u32(end) != kEndMarker || get_u32(end + 4) != own_tiles(h) ||
      std::memcmp(end + 8, kEnd, 4) != 0)
    return say(ShardState::Damaged, "incomplete (no end record)");
  return say(ShardState::Complete, "complete");
}

ShardHeader read_shard_header(const std::string& path) {
  FileHandle f = open_file(path, "rb");
  if (!f) throw std::runtime_error(path + ": missing");
  ShardHeader h;
  if (!parse_header(f.get(), &h)) throw std::runtime_error(path + ": not a shard file");
  return h;
}

ShardWriter::ShardWriter(const std::string& output, const ShardHeader& header)
    : h_(header), path_(shard_path(output, header.index, header.count)) {
  file_ = std::make_unique<AtomicFile>(path_);
  out_ = open_file(file_->temp_path(), "wb");
  if (!out_) throw std::runtime_error(path_ + ": cannot write its temporary file");
  std::string line = header_line(h_);
  put(line.data(), line.size());
}

ShardWriter::~ShardWriter() = default;

void ShardWriter::put(const void* data, size_t n) {
  if (std::fwrite(data, 1, n, out_.get()) != n)
    throw std::runtime_error(path_ + ": cannot write (disk full?)");
}

void ShardWriter::write_band(const Image& band, int y0) {
  if (band.width != h_.width || y0 != next_row_ || band.height > h_.height - y0 ||
      (band.height % kTileSize != 0 && y0 + band.height != h_.height))
    throw std::logic_error(path_ + ": bands must cover the image in order, in whole tile rows");
  const int tiles_x = tiles_across(h_.width);
  for (int ty = 0; ty * kTileSize < band.height; ++ty) {
    const int row = y0 / kTileSize + ty;
    const int th = std::min(kTileSize, band.height - ty * kTileSize);
    for (int tx = 0; tx < tiles_x; ++tx) {
      const int64_t t = int64_t{row} * tiles_x + tx;
      if (t % h_.count != h_.index) continue;
      const int x0 = tx * kTileSize, tw = std::min(kTileSize, h_.width - x0);
      tile_.resize(static_cast<size_t>(tw) * th * 3);
      for (int y = 0; y < th; ++y)
        std::memcpy(&tile_[static_cast<size_t>(y) * tw * 3],
                    &band.rgb[(static_cast<size_t>(ty * kTileSize + y) * band.width + x0) * 3],
                    static_cast<size_t>(tw) * 3 * sizeof(float));
      // Level 1: most of deflate's gain on rendered images at a fraction of its time.
      uLongf n = compressBound(static_cast<uLong>(tile_.size() * sizeof(float)));
      packed_.resize(n);
      if (compress2(packed_.data(), &n, reinterpret_cast<const Bytef*>(tile_.data()),
                    static_cast<uLong>(tile_.size() * sizeof(float)), 1) != Z_OK)
        throw std::runtime_error(path_ + ": cannot compress a tile");
      uint32_t head[2] = {static_cast<uint32_t>(t), static_cast<uint32_t>(n)};
      put(head, sizeof head);
      put(packed_.data(), n);
      tiles_++;
    }
  }
  next_row_ += band.height;
}

void ShardWriter::finish() {
  if (next_row_ != h_.height || tiles_ != own_tiles(h_))
    throw std::logic_error(path_ + ": finished before its last tile");
  uint32_t end[2] = {kEndMarker, tiles_};
  put(end, sizeof end);
  put(kEnd, 4);
  if (!close_file(out_)) throw std::runtime_error(path_ + ": cannot write (disk full?)");
  file_->commit();
}

ShardReader::ShardReader(const std::string& path, const ShardHeader& want) : path_(path) {
  std::string why;
  if (shard_state(path, want, &why) != ShardState::Complete)
    throw std::runtime_error(path + ": " + why);
  in_ = open_file(path, "rb", 64 << 10);  // a merge holds every shard open
  ShardHeader h;
  if (!in_ || !parse_header(in_.get(), &h)) throw std::runtime_error(path + ": cannot read it");
}

void ShardReader::read_tile(uint32_t t, Image& band, int x0, int tw, int th) {
  unsigned char head[8];
  if (std::fread(head, 1, 8, in_.get()) != 8 || get_u32(head) != t)
    throw std::runtime_error(path_ + ": damaged (tile " + std::to_string(t) +
                             " not where expected)");
  uint32_t n = get_u32(head + 4);
  packed_.resize(n);
  tile_.resize(static_cast<size_t>(tw) * th * 3);
  uLongf size = static_cast<uLongf>(tile_.size() * sizeof(float));
  if (std::fread(packed_.data(), 1, n, in_.get()) != n ||
      uncompress(reinterpret_cast<Bytef*>(tile_.data()), &size, packed_.data(), n) != Z_OK ||
      size != tile_.size() * sizeof(float))
    throw std::runtime_error(path_ + ": damaged (tile " + std::to_string(t) + ")");
  for (int y = 0; y < th; ++y)
    std::memcpy(&band.rgb[(static_cast<size_t>(y) * band.width + x0) * 3],
                &tile_[static_cast<size_t>(y) * tw * 3],
                static_cast<size_t>(tw) * 3 * sizeof(float));
}

}  // namespace boxwood

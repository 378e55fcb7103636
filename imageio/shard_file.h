// One shard of a render split over processes (`render --tiles I/N`): the
// shard's own 32x32 tiles — those whose row-major index t has t % N == I —
// and nothing else, as linear floats, each tile compressed on its own. A
// shard file appears whole or not at all (base/atomic_file.h), so a process
// killed while it renders leaves no shard behind, and a re-submitted job can
// tell the shards that are done from those it must render again.
//
// The file: a text line "BOXWOOD-SHARD 1 width=W height=H tile=32 index=I
// count=N job=HEX\n"; for each of the shard's tiles in increasing index t, a
// record of u32 t, u32 n and n bytes of zlib-deflated float32 RGB (the tile's
// rows, clipped at the image's edge); then u32 0xFFFFFFFF, u32 the number of
// tiles, "END\n". Integers little-endian.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "base/file_handle.h"
#include "core/image.h"

namespace boxwood {

class AtomicFile;

struct ShardHeader {
  int width = 0, height = 0;  // the whole image
  int index = 0, count = 1;   // shard I of N
  // What was rendered (scene, view, settings, renderer): a shard of another
  // job is never taken for this one's.
  uint64_t job = 0;
  bool operator==(const ShardHeader&) const = default;
};

// Where shard I of N of the image `output` is written: "OUTPUT.shard-I-of-N".
std::string shard_path(const std::string& output, int index, int count);

enum class ShardState { Missing, Complete, Damaged, OtherJob };
// Whether the file at `path` is a complete shard of exactly `want`; reads
// only its header and its end. `why` (if given) says what is wrong.
ShardState shard_state(const std::string& path, const ShardHeader& want,
                       std::string* why = nullptr);

class ShardWriter {
 public:
  // Writes shard_path(output, ...) atomically. Throws std::runtime_error.
  ShardWriter(const std::string& output, const ShardHeader& header);
  ~ShardWriter();
  ShardWriter(const ShardWriter&) = delete;
  ShardWriter& operator=(const ShardWriter&) = delete;

  // The rows [y0, y0 + band.height) of the image, in order from the top: y0
  // and band.height are multiples of the tile size (but for the last band).
  // Only the shard's own tiles are read from it.
  void write_band(const Image& band, int y0);
  // After the last band: the trailer, then the file moved into place.
  void finish();
  const std::string& path() const { return path_; }

 private:
  void put(const void* data, size_t n);
  ShardHeader h_;
  std::string path_;
  std::unique_ptr<AtomicFile> file_;
  FileHandle out_;
  int next_row_ = 0;
  uint32_t tiles_ = 0;
  std::vector<float> tile_;
  std::vector<unsigned char> packed_;
};

// Reads a complete shard's tiles in order. Throws std::runtime_error naming
// the file if it is missing, damaged or of another job.
class ShardReader {
 public:
  ShardReader(const std::string& path, const ShardHeader& want);
  // Tile `t` (the shard's next one) into rows [0, th) and columns [x0, x0 + tw)
  // of `band`.
  void read_tile(uint32_t t, Image& band, int x0, int tw, int th);

 private:
  std::string path_;
  FileHandle in_;
  std::vector<unsigned char> packed_;
  std::vector<float> tile_;
};

// The header line of the shard at `path` (to learn a merge's size and job
// from its first shard). Throws std::runtime_error.
ShardHeader read_shard_header(const std::string& path);

}  // namespace boxwood

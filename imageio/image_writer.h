// An image encoded a band of rows at a time, top to bottom, to a file or to
// memory: a render larger than memory is written as it is made, and every
// image — a tile in memory, a render, a merge of shards — goes through the
// same encoder, so the same pixels are the same bytes. 8-bit formats (PNG,
// JPEG) get the sRGB transfer curve; EXR and float TIFF keep linear light.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "base/file_handle.h"
#include "core/image.h"

namespace boxwood {

class AtomicFile;
class PngRowWriter;
struct OiioWriter;

class ImageWriter {
 public:
  // To the file `path`, whose extension names the format (image_io.h). It
  // appears whole when finish() returns, or not at all (a temporary beside
  // it, then a rename). Throws std::runtime_error naming `path`.
  ImageWriter(const std::string& path, int width, int height);
  // To memory, in format `ext` ("png", "jpg", "exr", "tif").
  struct InMemory {
    std::string ext;
  };
  ImageWriter(const InMemory& format, int width, int height);
  ~ImageWriter();
  ImageWriter(const ImageWriter&) = delete;
  ImageWriter& operator=(const ImageWriter&) = delete;

  // The next rows.height rows; rows.width must be the image's. Throws.
  void write_rows(const Image& rows);
  // After the last row: the file committed (returns ""), or the bytes.
  std::string finish();

 private:
  void open(const std::string& ext);
  [[noreturn]] void fail(const std::exception& e) const;

  std::string name_;  // the path, or "<memory>.EXT", for messages
  int width_, height_, next_row_ = 0;
  bool srgb8_ = false;
  struct AbandonOiio {
    void operator()(OiioWriter* w) const;
  };
  std::unique_ptr<AtomicFile> file_;
  FileHandle stream_;   // PNG's bytes to the file
  std::string memory_;  // PNG's bytes in memory
  std::unique_ptr<PngRowWriter> png_;
  std::unique_ptr<OiioWriter, AbandonOiio> oiio_;
  std::vector<uint8_t> srgb_;  // one band in 8 bits
};

// The 8-bit sRGB encoding of a linear sample (clamped to [0, 1]).
uint8_t to_srgb8(float linear);
// to_srgb8 of each of n samples, the same bytes without a pow per sample: by
// table, from the least sample that gives each code (to_srgb8 never falls as
// its argument grows; tests check the two agree).
void to_srgb8(const float* linear, size_t n, uint8_t* out);

}  // namespace boxwood

// PNG through libpng: the format of every tile the service sends and the
// default of `render`, so it is coded here rather than through OpenImageIO,
// whose dependency tree costs half a second of dynamic linking at every
// process start (docs/ARCHITECTURE.md, "Image files").
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace boxwood {

// 8-bit RGB, row-major, row 0 at the top.
struct Rgb8 {
  int width = 0, height = 0;
  std::vector<uint8_t> px;  // 3 bytes per pixel
};

// A PNG (8-bit RGB, sRGB) encoded a row at a time, top to bottom, its bytes
// handed to `sink` as they come: an image file larger than memory is written
// without holding it, and a tile in memory is the same bytes as a file of the
// same pixels (one encoder serves both).
class PngRowWriter {
 public:
  // Receives the file's bytes in order; throws std::runtime_error to fail.
  using Sink = std::function<void(std::string_view)>;
  PngRowWriter(int width, int height, Sink sink);
  ~PngRowWriter();
  PngRowWriter(const PngRowWriter&) = delete;
  PngRowWriter& operator=(const PngRowWriter&) = delete;

  // The next row: width * 3 bytes. Throws std::runtime_error.
  void write_row(const uint8_t* rgb);
  // After the last row: the end of the file. Throws std::runtime_error.
  void finish();

 private:
  struct Callbacks;  // libpng's, in the .cpp
  friend struct Callbacks;
  bool start(int width, int height);
  void release();
  [[noreturn]] void fail();

  void* png_ = nullptr;   // png_structp
  void* info_ = nullptr;  // png_infop
  Sink sink_;
  std::string error_;
};

// The PNG file's bytes. Throws std::runtime_error on failure.
std::string encode_png(const Rgb8& img);

// A PNG file as 8-bit RGB (grey and alpha are converted; 16-bit is reduced).
// Throws std::runtime_error naming `path` on failure.
Rgb8 read_png(const std::string& path);

// Whether the file starts with the PNG signature.
bool looks_like_png(const std::string& path);

}  // namespace boxwood

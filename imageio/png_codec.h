// PNG through libpng's simplified API: the format of every tile the service
// sends and the default of `render`, so it is coded here rather than through
// OpenImageIO, whose dependency tree costs half a second of dynamic linking
// at every process start (docs/ARCHITECTURE.md, "Image files").
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace boxwood {

// 8-bit RGB, row-major, row 0 at the top.
struct Rgb8 {
  int width = 0, height = 0;
  std::vector<uint8_t> px;  // 3 bytes per pixel
};

// The PNG file's bytes. Throws std::runtime_error on failure.
std::string encode_png(const Rgb8& img);

// A PNG file as 8-bit RGB (grey and alpha are converted; 16-bit is reduced).
// Throws std::runtime_error naming `path` on failure.
Rgb8 read_png(const std::string& path);

// Whether the file starts with the PNG signature.
bool looks_like_png(const std::string& path);

}  // namespace boxwood

// The formats other than PNG (JPEG, OpenEXR, TIFF, and reading anything)
// through OpenImageIO, in a module loaded on first use: a process that only
// writes PNG never maps OpenImageIO's two hundred libraries
// (docs/ARCHITECTURE.md, "Image files").
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace boxwood {

// An image as OpenImageIO decoded it: 3 floats per pixel, 8-bit files'
// samples still sRGB-encoded (in [0, 1]), others linear.
struct DecodedImage {
  int width = 0, height = 0;
  bool srgb8 = false;
  std::vector<float> rgb;
};

// An image being written through OpenImageIO, rows top to bottom.
struct OiioWriter;

// The module's entry points. Failures throw std::runtime_error.
struct OiioCodec {
  // A writer of format `ext` ("jpg", "exr", "tif") to the file at `path`, or
  // to memory when `path` is empty; samples are 8-bit sRGB (srgb8, for jpg)
  // or linear floats.
  OiioWriter* (*open)(const std::string& path, const std::string& ext, int width, int height,
                      bool srgb8);
  // The next `rows` rows, 3 samples a pixel: 8-bit (srgb8) or floats.
  void (*write_rows)(OiioWriter* w, int rows, const uint8_t* srgb8, const float* linear);
  // Ends the image and frees the writer: the file's bytes when it was written
  // to memory (empty otherwise). Frees it on failure too.
  std::string (*close)(OiioWriter* w);
  // Frees an unfinished writer (no throw).
  void (*abandon)(OiioWriter* w);
  DecodedImage (*read)(const std::string& path);
};

// The module, loaded on the first call (thread-safe). Throws if it cannot be
// loaded, with dlerror's reason.
const OiioCodec& oiio_codec();

}  // namespace boxwood

// What the module exports (C linkage: dlsym finds it by this name).
extern "C" const boxwood::OiioCodec* boxwood_oiio_codec();

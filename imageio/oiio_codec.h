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

// The module's entry points. Failures throw std::runtime_error.
struct OiioCodec {
  // The file's bytes in format `ext` ("jpg", "exr", "tif"): from 8-bit
  // samples (srgb8, for jpg) or linear floats (otherwise); one is null.
  std::string (*encode)(int width, int height, const uint8_t* srgb8, const float* linear,
                        const std::string& ext);
  DecodedImage (*read)(const std::string& path);
};

// The module, loaded on the first call (thread-safe). Throws if it cannot be
// loaded, with dlerror's reason.
const OiioCodec& oiio_codec();

}  // namespace boxwood

// What the module exports (C linkage: dlsym finds it by this name).
extern "C" const boxwood::OiioCodec* boxwood_oiio_codec();

// Image files: the formats, whole images to memory or to a file (through
// imageio/image_writer.h), and reading any image back.
#pragma once
#include <string>

#include "core/image.h"

namespace boxwood {

// The extension of `path`, lower case, "jpeg" as "jpg" and "tiff" as "tif"
// ("" when it has none).
std::string image_extension(const std::string& path);

// True for the extensions we write: .png .jpg .jpeg .exr .tif .tiff.
bool supported_image_path(const std::string& path);

// Encoded bytes of the image in the format named by `ext` ("png", "jpg", "exr").
std::string encode_image(const Image& img, const std::string& ext);

// Loads now what writing `path` will need (the OpenImageIO module, for every
// format but PNG), so that a render fails before it starts, not after, if its
// output cannot be written. Throws std::runtime_error.
void prepare_image_output(const std::string& path);

// Writes atomically (a temporary file beside `path`, then a rename). Throws
// std::runtime_error with the reason on failure.
void write_image(const Image& img, const std::string& path);

// Reads any image OpenImageIO knows, as linear RGB (8-bit files are decoded
// from sRGB). Throws std::runtime_error on failure.
Image read_image(const std::string& path);

}  // namespace boxwood

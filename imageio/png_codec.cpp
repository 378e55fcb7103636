#include "imageio/png_codec.h"

#include <png.h>

#include <fstream>
#include <memory>
#include <stdexcept>

namespace boxwood {

std::string encode_png(const Rgb8& img) {
  png_image im{};
  im.version = PNG_IMAGE_VERSION;
  im.width = static_cast<png_uint_32>(img.width);
  im.height = static_cast<png_uint_32>(img.height);
  im.format = PNG_FORMAT_RGB;
  // One pass into a buffer of the worst-case size (libpng's bound), rather
  // than libpng's two (the size, then the bytes), which encode twice.
  png_alloc_size_t size = PNG_IMAGE_PNG_SIZE_MAX(im);
  std::unique_ptr<char[]> buf(new char[size]);
  if (!png_image_write_to_memory(&im, buf.get(), &size, 0, img.px.data(), 0, nullptr))
    throw std::runtime_error(std::string("PNG encoding failed: ") + im.message);
  return std::string(buf.get(), size);
}

Rgb8 read_png(const std::string& path) {
  png_image im{};
  im.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&im, path.c_str()))
    throw std::runtime_error(path + ": " + im.message);
  im.format = PNG_FORMAT_RGB;
  Rgb8 img;
  img.width = static_cast<int>(im.width);
  img.height = static_cast<int>(im.height);
  img.px.resize(PNG_IMAGE_SIZE(im));
  // Composited on black, and with no gamma conversion: the samples as stored.
  png_color black{0, 0, 0};
  if (!png_image_finish_read(&im, &black, img.px.data(), 0, nullptr)) {
    std::string why = im.message;
    png_image_free(&im);
    throw std::runtime_error(path + ": " + why);
  }
  return img;
}

bool looks_like_png(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  png_byte sig[8] = {};
  in.read(reinterpret_cast<char*>(sig), sizeof sig);
  return in.gcount() == 8 && png_sig_cmp(sig, 0, 8) == 0;
}

}  // namespace boxwood

#include "imageio/png_codec.h"

#include <png.h>

#include <fstream>
#include <memory>
#include <stdexcept>

namespace boxwood {

namespace {

png_structp as_png(void* p) {
  return static_cast<png_structp>(p);
}

}  // namespace

// libpng reports errors by calling on_error, which must not return: it jumps
// back to the setjmp of the call in progress (no C++ object lives between the
// two), and that call throws. Errors of the sink are carried the same way, as
// no exception may unwind through libpng's C frames.
struct PngRowWriter::Callbacks {
  static void on_write(png_structp png, png_bytep data, size_t size) {
    auto* self = static_cast<PngRowWriter*>(png_get_io_ptr(png));
    bool ok = true;
    try {
      self->sink_(std::string_view(reinterpret_cast<const char*>(data), size));
    } catch (const std::exception& e) {
      self->error_ = e.what();
      ok = false;
    }
    if (!ok) png_error(png, "the write failed");
  }
  static void on_error(png_structp png, png_const_charp message) {
    auto* self = static_cast<PngRowWriter*>(png_get_error_ptr(png));
    if (self->error_.empty()) self->error_ = std::string("PNG encoding failed: ") + message;
    png_longjmp(png, 1);
  }
};

PngRowWriter::PngRowWriter(int width, int height, Sink sink) : sink_(std::move(sink)) {
  png_ = png_create_write_struct(PNG_LIBPNG_VER_STRING, this, &Callbacks::on_error, nullptr);
  if (!png_) throw std::runtime_error("PNG encoding failed: out of memory");
  info_ = png_create_info_struct(as_png(png_));
  if (!info_ || !start(width, height)) {
    std::string why = error_.empty() ? "PNG encoding failed" : error_;
    release();
    throw std::runtime_error(why);
  }
}

bool PngRowWriter::start(int width, int height) {
  png_structp png = as_png(png_);
  png_infop info = static_cast<png_infop>(info_);
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_write_fn(png, this, &Callbacks::on_write, nullptr);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_set_sRGB(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
  // One filter, the previous-pixel difference: libpng's default tries all five
  // on every row and keeps the best, several times the encoding's cost for a
  // few percent of its size on renders.
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
  png_write_info(png, info);
  return true;
}

PngRowWriter::~PngRowWriter() {
  release();
}

void PngRowWriter::release() {
  png_structp png = as_png(png_);
  png_infop info = static_cast<png_infop>(info_);
  if (png) png_destroy_write_struct(&png, info ? &info : nullptr);
  png_ = info_ = nullptr;
}

void PngRowWriter::write_row(const uint8_t* rgb) {
  if (setjmp(png_jmpbuf(as_png(png_)))) fail();
  png_write_row(as_png(png_), rgb);
}

void PngRowWriter::finish() {
  if (setjmp(png_jmpbuf(as_png(png_)))) fail();
  png_write_end(as_png(png_), static_cast<png_infop>(info_));
}

void PngRowWriter::fail() {
  throw std::runtime_error(error_.empty() ? "PNG encoding failed" : error_);
}

std::string encode_png(const Rgb8& img) {
  std::string out;
  out.reserve(img.px.size() / 2 + 1024);
  PngRowWriter w(img.width, img.height, [&out](std::string_view b) { out.append(b); });
  for (int y = 0; y < img.height; ++y) w.write_row(&img.px[static_cast<size_t>(y) * img.width * 3]);
  w.finish();
  return out;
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

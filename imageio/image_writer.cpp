#include "imageio/image_writer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "base/atomic_file.h"
#include "imageio/image_io.h"
#include "imageio/oiio_codec.h"
#include "imageio/png_codec.h"

namespace boxwood {

uint8_t to_srgb8(float v) {
  double x = std::clamp(static_cast<double>(v), 0.0, 1.0);
  double s = x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1 / 2.4) - 0.055;
  return static_cast<uint8_t>(std::lround(s * 255));
}

ImageWriter::ImageWriter(const std::string& path, int width, int height)
    : name_(path), width_(width), height_(height) {
  if (!supported_image_path(path))
    throw std::runtime_error(path + ": unsupported image type (use .png, .jpg, .exr or .tif)");
  file_ = std::make_unique<AtomicFile>(path);
  try {
    open(image_extension(path));
  } catch (const std::exception& e) {
    fail(e);
  }
}

ImageWriter::ImageWriter(const InMemory& format, int width, int height)
    : name_("<memory>." + format.ext), width_(width), height_(height) {
  try {
    open(image_extension("x." + format.ext));
  } catch (const std::exception& e) {
    fail(e);
  }
}

void ImageWriter::open(const std::string& ext) {
  srgb8_ = ext == "png" || ext == "jpg";
  if (ext != "png") {
    oiio_.reset(oiio_codec().open(file_ ? file_->temp_path() : "", ext, width_, height_, srgb8_));
    return;
  }
  PngRowWriter::Sink sink = [this](std::string_view b) { memory_.append(b); };
  if (file_) {
    stream_ = open_file(file_->temp_path(), "wb");
    if (!stream_) throw std::runtime_error("cannot open its temporary file");
    sink = [this](std::string_view b) {
      if (std::fwrite(b.data(), 1, b.size(), stream_.get()) != b.size())
        throw std::runtime_error("the write failed (disk full?)");
    };
  }
  png_ = std::make_unique<PngRowWriter>(width_, height_, std::move(sink));
}

ImageWriter::~ImageWriter() = default;

void ImageWriter::AbandonOiio::operator()(OiioWriter* w) const {
  oiio_codec().abandon(w);
}

void ImageWriter::fail(const std::exception& e) const {
  throw std::runtime_error(name_ + ": cannot write: " + e.what());
}

void ImageWriter::write_rows(const Image& rows) {
  if (rows.width != width_ || rows.height > height_ - next_row_)
    throw std::logic_error(name_ + ": rows of the wrong width, or beyond the image");
  try {
    const size_t samples = rows.rgb.size();
    if (srgb8_) {
      srgb_.resize(samples);
      for (size_t i = 0; i < samples; ++i) srgb_[i] = to_srgb8(rows.rgb[i]);
    }
    if (png_) {
      for (int y = 0; y < rows.height; ++y)
        png_->write_row(&srgb_[static_cast<size_t>(y) * width_ * 3]);
    } else {
      oiio_codec().write_rows(oiio_.get(), rows.height, srgb8_ ? srgb_.data() : nullptr,
                              srgb8_ ? nullptr : rows.rgb.data());
    }
  } catch (const std::exception& e) {
    fail(e);
  }
  next_row_ += rows.height;
}

std::string ImageWriter::finish() {
  if (next_row_ != height_)
    throw std::logic_error(name_ + ": finished after " + std::to_string(next_row_) + " of " +
                           std::to_string(height_) + " rows");
  std::string bytes;
  try {
    if (png_) {
      png_->finish();
      bytes = std::move(memory_);
    } else {
      bytes = oiio_codec().close(oiio_.release());  // which frees it, whatever happens
    }
    if (stream_ && !close_file(stream_)) throw std::runtime_error("the write failed (disk full?)");
  } catch (const std::exception& e) {
    fail(e);
  }
  if (file_) file_->commit();
  return bytes;
}

}  // namespace boxwood

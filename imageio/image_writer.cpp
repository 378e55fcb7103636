#include "imageio/image_writer.h"

#include <algorithm>
#include <array>
#include <bit>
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

namespace {

// Non-negative floats are ordered as their bits are.
uint32_t bits_of(float v) {
  return std::bit_cast<uint32_t>(v);
}

struct SrgbTable {
  static constexpr uint32_t kOne = 0x3F800000;  // 1.0f
  static constexpr int kShift = 15;             // buckets of 2^15 floats
  std::array<float, 257> least{};               // least[k]: the least v with code k (256: none)
  std::vector<uint8_t> start;                   // the code at each bucket's first float

  SrgbTable() : start((kOne >> kShift) + 1) {
    least[0] = 0;
    for (int k = 1; k <= 255; ++k) {
      uint32_t lo = bits_of(least[static_cast<size_t>(k - 1)]), hi = kOne;  // code(hi) = 255
      while (lo < hi) {
        uint32_t mid = lo + (hi - lo) / 2;
        if (to_srgb8(std::bit_cast<float>(mid)) >= k)
          hi = mid;
        else
          lo = mid + 1;
      }
      least[static_cast<size_t>(k)] = std::bit_cast<float>(lo);
    }
    least[256] = INFINITY;
    for (size_t i = 0; i < start.size(); ++i)
      start[i] = to_srgb8(std::bit_cast<float>(static_cast<uint32_t>(i << kShift)));
  }
  uint8_t code(float v) const {
    if (!(v > 0)) return 0;  // NaN too, as lround's domain error gives on x86
    if (v >= 1) return 255;
    unsigned k = start[bits_of(v) >> kShift];
    while (v >= least[k + 1]) ++k;
    return static_cast<uint8_t>(k);
  }
};

}  // namespace

void to_srgb8(const float* linear, size_t n, uint8_t* out) {
  static const SrgbTable table;
  for (size_t i = 0; i < n; ++i) out[i] = table.code(linear[i]);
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
      to_srgb8(rows.rgb.data(), samples, srgb_.data());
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

#include "imageio/image_io.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "base/atomic_file.h"
#include "imageio/oiio_codec.h"
#include "imageio/png_codec.h"

namespace boxwood {

namespace {

std::string extension(const std::string& path) {
  size_t dot = path.rfind('.');
  if (dot == std::string::npos || path.find('/', dot) != std::string::npos) return "";
  std::string e = path.substr(dot + 1);
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  if (e == "jpeg") e = "jpg";
  if (e == "tiff") e = "tif";
  return e;
}

uint8_t to_srgb8(float v) {
  double x = std::clamp(static_cast<double>(v), 0.0, 1.0);
  double s = x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1 / 2.4) - 0.055;
  return static_cast<uint8_t>(std::lround(s * 255));
}

float from_srgb(double x) {
  return static_cast<float>(x <= 0.04045 ? x / 12.92 : std::pow((x + 0.055) / 1.055, 2.4));
}

Rgb8 srgb8_of(const Image& img) {
  Rgb8 out{img.width, img.height, std::vector<uint8_t>(img.rgb.size())};
  for (size_t i = 0; i < out.px.size(); ++i) out.px[i] = to_srgb8(img.rgb[i]);
  return out;
}

}  // namespace

bool supported_image_path(const std::string& path) {
  std::string e = extension(path);
  return e == "png" || e == "jpg" || e == "exr" || e == "tif";
}

std::string encode_image(const Image& img, const std::string& ext) {
  std::string e = extension("x." + ext);
  if (e == "png") return encode_png(srgb8_of(img));
  if (e == "jpg") {
    Rgb8 px = srgb8_of(img);
    return oiio_codec().encode(img.width, img.height, px.px.data(), nullptr, e);
  }
  return oiio_codec().encode(img.width, img.height, nullptr, img.rgb.data(), e);
}

void prepare_image_output(const std::string& path) {
  if (extension(path) != "png") oiio_codec();
}

void write_image(const Image& img, const std::string& path) {
  if (!supported_image_path(path))
    throw std::runtime_error(path + ": unsupported image type (use .png, .jpg, .exr or .tif)");
  std::string bytes;
  try {
    bytes = encode_image(img, extension(path));
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": cannot write: " + e.what());
  }
  write_file_atomically(path, bytes);
}

Image read_image(const std::string& path) {
  Image img;
  if (looks_like_png(path)) {
    Rgb8 px = read_png(path);
    img = Image(px.width, px.height);
    for (size_t i = 0; i < px.px.size(); ++i) img.rgb[i] = from_srgb(px.px[i] / 255.0);
    return img;
  }
  DecodedImage d = oiio_codec().read(path);
  img = Image(d.width, d.height);
  for (size_t i = 0; i < d.rgb.size(); ++i) img.rgb[i] = d.srgb8 ? from_srgb(d.rgb[i]) : d.rgb[i];
  return img;
}

}  // namespace boxwood

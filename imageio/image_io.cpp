#include "imageio/image_io.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "imageio/image_writer.h"
#include "imageio/oiio_codec.h"
#include "imageio/png_codec.h"

namespace boxwood {

std::string image_extension(const std::string& path) {
  size_t dot = path.rfind('.');
  if (dot == std::string::npos || path.find('/', dot) != std::string::npos) return "";
  std::string e = path.substr(dot + 1);
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  if (e == "jpeg") e = "jpg";
  if (e == "tiff") e = "tif";
  return e;
}

namespace {

float from_srgb(double x) {
  return static_cast<float>(x <= 0.04045 ? x / 12.92 : std::pow((x + 0.055) / 1.055, 2.4));
}

}  // namespace

bool supported_image_path(const std::string& path) {
  std::string e = image_extension(path);
  return e == "png" || e == "jpg" || e == "exr" || e == "tif";
}

std::string encode_image(const Image& img, const std::string& ext) {
  ImageWriter w(ImageWriter::InMemory{ext}, img.width, img.height);
  w.write_rows(img);
  return w.finish();
}

void prepare_image_output(const std::string& path) {
  if (image_extension(path) != "png") oiio_codec();
}

void write_image(const Image& img, const std::string& path) {
  ImageWriter w(path, img.width, img.height);
  w.write_rows(img);
  w.finish();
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

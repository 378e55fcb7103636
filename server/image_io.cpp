#include "server/image_io.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace boxwood {

namespace {

std::string extension(const std::string& path) {
  size_t dot = path.rfind('.');
  if (dot == std::string::npos || path.find('/', dot) != std::string::npos) return "";
  std::string e = path.substr(dot + 1);
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

bool is_8bit(const std::string& ext) { return ext == "png" || ext == "jpg" || ext == "jpeg"; }

uint8_t to_srgb8(float v) {
  double x = std::clamp(static_cast<double>(v), 0.0, 1.0);
  double s = x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1 / 2.4) - 0.055;
  return static_cast<uint8_t>(std::lround(s * 255));
}

float from_srgb8(float s) {
  double x = s;
  return static_cast<float>(x <= 0.04045 ? x / 12.92 : std::pow((x + 0.055) / 1.055, 2.4));
}

void write_to(OIIO::ImageOutput& out, const Image& img, const std::string& ext,
              const std::string& name) {
  OIIO::ImageSpec spec(img.width, img.height, 3, is_8bit(ext) ? OIIO::TypeDesc::UINT8
                                                               : OIIO::TypeDesc::FLOAT);
  if (ext == "exr") spec.attribute("compression", "zip");
  if (!out.open(name, spec)) throw std::runtime_error(out.geterror());
  bool ok;
  if (is_8bit(ext)) {
    std::vector<uint8_t> px(img.rgb.size());
    for (size_t i = 0; i < px.size(); ++i) px[i] = to_srgb8(img.rgb[i]);
    ok = out.write_image(OIIO::TypeDesc::UINT8, px.data());
  } else {
    ok = out.write_image(OIIO::TypeDesc::FLOAT, img.rgb.data());
  }
  if (!ok || !out.close()) throw std::runtime_error(out.geterror());
}

}  // namespace

bool supported_image_path(const std::string& path) {
  std::string e = extension(path);
  return e == "png" || e == "jpg" || e == "jpeg" || e == "exr" || e == "tif" || e == "tiff";
}

std::string encode_image(const Image& img, const std::string& ext) {
  std::vector<unsigned char> buf;
  OIIO::Filesystem::IOVecOutput vec(buf);
  auto out = OIIO::ImageOutput::create("x." + ext);
  if (!out) throw std::runtime_error("no encoder for ." + ext);
  out->set_ioproxy(&vec);
  write_to(*out, img, ext, "x." + ext);
  return std::string(buf.begin(), buf.end());
}

void write_image(const Image& img, const std::string& path) {
  if (!supported_image_path(path))
    throw std::runtime_error(path + ": unsupported image type (use .png, .jpg, .exr or .tif)");
  std::string ext = extension(path);
  if (ext == "jpeg") ext = "jpg";
  if (ext == "tiff") ext = "tif";
  // The temporary keeps the real extension so OpenImageIO picks the format.
  std::string tmp = path + ".part-" + std::to_string(::getpid()) + "." + ext;
  auto out = OIIO::ImageOutput::create(tmp);
  if (!out) throw std::runtime_error(path + ": " + OIIO::geterror());
  try {
    write_to(*out, img, ext, tmp);
  } catch (const std::exception& e) {
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot write: " + e.what());
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot write (rename failed)");
  }
}

Image read_image(const std::string& path) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw std::runtime_error(path + ": " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  Image img(spec.width, spec.height);
  int ch = spec.nchannels;
  std::vector<float> px(static_cast<size_t>(spec.width) * spec.height * ch);
  if (!in->read_image(0, 0, 0, ch, OIIO::TypeDesc::FLOAT, px.data()))
    throw std::runtime_error(path + ": " + in->geterror());
  bool srgb = spec.format == OIIO::TypeDesc::UINT8;
  for (size_t i = 0; i < static_cast<size_t>(spec.width) * spec.height; ++i)
    for (int c = 0; c < 3; ++c) {
      float v = px[i * ch + std::min(c, ch - 1)];
      img.rgb[i * 3 + c] = srgb ? from_srgb8(v) : v;
    }
  return img;
}

}  // namespace boxwood

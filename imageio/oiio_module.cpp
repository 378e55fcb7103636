// The module itself: OpenImageIO's only translation unit.
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <stdexcept>

#include "imageio/oiio_codec.h"

namespace boxwood {
namespace {

std::string encode(int width, int height, const uint8_t* srgb8, const float* linear,
                   const std::string& ext) {
  std::vector<unsigned char> buf;
  OIIO::Filesystem::IOVecOutput vec(buf);
  std::string name = "x." + ext;
  auto out = OIIO::ImageOutput::create(name);
  if (!out) throw std::runtime_error("no encoder for ." + ext + ": " + OIIO::geterror());
  out->set_ioproxy(&vec);
  OIIO::ImageSpec spec(width, height, 3, srgb8 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::FLOAT);
  if (ext == "exr") spec.attribute("compression", "zip");
  if (!out->open(name, spec)) throw std::runtime_error(out->geterror());
  bool ok = srgb8 ? out->write_image(OIIO::TypeDesc::UINT8, srgb8)
                  : out->write_image(OIIO::TypeDesc::FLOAT, linear);
  if (!ok || !out->close()) throw std::runtime_error(out->geterror());
  return std::string(buf.begin(), buf.end());
}

DecodedImage read(const std::string& path) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw std::runtime_error(path + ": " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  int ch = spec.nchannels;
  std::vector<float> px(static_cast<size_t>(spec.width) * spec.height * ch);
  if (!in->read_image(0, 0, 0, ch, OIIO::TypeDesc::FLOAT, px.data()))
    throw std::runtime_error(path + ": " + in->geterror());
  DecodedImage img;
  img.width = spec.width;
  img.height = spec.height;
  img.srgb8 = spec.format == OIIO::TypeDesc::UINT8;
  img.rgb.resize(static_cast<size_t>(spec.width) * spec.height * 3);
  for (size_t i = 0; i < static_cast<size_t>(spec.width) * spec.height; ++i)
    for (int c = 0; c < 3; ++c) img.rgb[i * 3 + c] = px[i * ch + std::min(c, ch - 1)];
  return img;
}

// One image at a time, on the caller's thread: no OpenImageIO or OpenEXR
// thread pool outlives the call (Boxwood's own threads do the parallel work).
const OiioCodec* make_codec() {
  OIIO::attribute("threads", 1);
  OIIO::attribute("exr_threads", -1);
  static const OiioCodec codec{encode, read};
  return &codec;
}

}  // namespace
}  // namespace boxwood

extern "C" const boxwood::OiioCodec* boxwood_oiio_codec() {
  static const boxwood::OiioCodec* codec = boxwood::make_codec();
  return codec;
}

// The module itself: OpenImageIO's only translation unit.
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <memory>
#include <stdexcept>

#include "imageio/oiio_codec.h"

// Declared in oiio_codec.h; only the module knows what it holds. The output
// is destroyed before the proxy it writes to.
struct boxwood::OiioWriter {
  std::vector<unsigned char> bytes;  // when written to memory
  std::unique_ptr<OIIO::Filesystem::IOVecOutput> memory;
  std::unique_ptr<OIIO::ImageOutput> out;
  OIIO::TypeDesc type;
  int next_row = 0;
};

namespace boxwood {
namespace {

OiioWriter* open(const std::string& path, const std::string& ext, int width, int height,
                 bool srgb8) {
  auto w = std::make_unique<OiioWriter>();
  std::string name = path.empty() ? "x." + ext : path;
  w->out = OIIO::ImageOutput::create("x." + ext);
  if (!w->out) throw std::runtime_error("no encoder for ." + ext + ": " + OIIO::geterror());
  if (path.empty()) {
    w->memory = std::make_unique<OIIO::Filesystem::IOVecOutput>(w->bytes);
    w->out->set_ioproxy(w->memory.get());
  }
  w->type = srgb8 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::FLOAT;
  OIIO::ImageSpec spec(width, height, 3, w->type);
  if (ext == "exr") spec.attribute("compression", "zip");
  // No time stamp: the same pixels make the same file, whenever and however
  // they were rendered (a merge of shards equals a single render, byte for byte).
  spec.attribute("DateTime", "");
  if (!w->out->open(name, spec)) throw std::runtime_error(w->out->geterror());
  return w.release();
}

void write_rows(OiioWriter* w, int rows, const uint8_t* srgb8, const float* linear) {
  const void* data = srgb8 ? static_cast<const void*>(srgb8) : static_cast<const void*>(linear);
  if (!w->out->write_scanlines(w->next_row, w->next_row + rows, 0, w->type, data))
    throw std::runtime_error(w->out->geterror());
  w->next_row += rows;
}

std::string close(OiioWriter* raw) {
  std::unique_ptr<OiioWriter> w(raw);
  if (!w->out->close()) throw std::runtime_error(w->out->geterror());
  return std::string(w->bytes.begin(), w->bytes.end());
}

void abandon(OiioWriter* w) {
  delete w;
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
  static const OiioCodec codec{open, write_rows, close, abandon, read};
  return &codec;
}

}  // namespace
}  // namespace boxwood

extern "C" const boxwood::OiioCodec* boxwood_oiio_codec() {
  static const boxwood::OiioCodec* codec = boxwood::make_codec();
  return codec;
}

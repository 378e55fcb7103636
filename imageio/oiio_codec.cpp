#include "imageio/oiio_codec.h"

#include "base/module.h"

namespace boxwood {

const OiioCodec& oiio_codec() {
  static const OiioCodec* codec = reinterpret_cast<decltype(&boxwood_oiio_codec)>(
      load_module_symbol(BOXWOOD_OIIO_MODULE_NAME, BOXWOOD_OIIO_MODULE_PATH, "boxwood_oiio_codec",
                         "OpenImageIO"))();
  return *codec;
}

}  // namespace boxwood

#include "imageio/oiio_codec.h"

#include <dlfcn.h>

#include <filesystem>
#include <stdexcept>

namespace boxwood {

namespace {

// Beside the library that holds this code (the build tree keeps them
// together), else where the build put it.
const OiioCodec* load() {
  std::vector<std::string> candidates;
  Dl_info info{};
  if (dladdr(reinterpret_cast<const void*>(&oiio_codec), &info) && info.dli_fname)
    candidates.push_back(
        (std::filesystem::path(info.dli_fname).parent_path() / BOXWOOD_OIIO_MODULE_NAME).string());
  candidates.push_back(BOXWOOD_OIIO_MODULE_PATH);
  std::string why;
  for (const std::string& path : candidates) {
    void* lib = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
      why = ::dlerror();
      continue;
    }
    auto entry =
        reinterpret_cast<decltype(&boxwood_oiio_codec)>(::dlsym(lib, "boxwood_oiio_codec"));
    if (!entry) throw std::runtime_error(path + ": no boxwood_oiio_codec");
    return entry();  // never closed: the codec lives as long as the process
  }
  throw std::runtime_error("cannot load the OpenImageIO module: " + why);
}

}  // namespace

const OiioCodec& oiio_codec() {
  static const OiioCodec* codec = load();
  return *codec;
}

}  // namespace boxwood

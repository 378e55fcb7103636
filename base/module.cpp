#include "base/module.h"

#include <dlfcn.h>

#include <filesystem>
#include <stdexcept>
#include <vector>

namespace boxwood {

void* load_module_symbol(const std::string& file_name, const std::string& build_path,
                         const char* symbol, const std::string& what) {
  std::vector<std::string> candidates;
  Dl_info info{};
  if (dladdr(reinterpret_cast<const void*>(&load_module_symbol), &info) && info.dli_fname)
    candidates.push_back(
        (std::filesystem::path(info.dli_fname).parent_path() / file_name).string());
  candidates.push_back(build_path);
  std::string why;
  for (const std::string& path : candidates) {
    void* lib = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
      why = ::dlerror();
      continue;
    }
    void* entry = ::dlsym(lib, symbol);
    if (!entry) throw std::runtime_error(path + ": no " + symbol);
    return entry;
  }
  throw std::runtime_error("cannot load the " + what + " module: " + why);
}

}  // namespace boxwood

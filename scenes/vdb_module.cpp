#include "scenes/vdb_module.h"

#include <dlfcn.h>

#include <filesystem>
#include <stdexcept>
#include <vector>

#include "scenes/vdb_import.h"

namespace boxwood {

namespace {

// Beside the library that holds this code (the build tree keeps them
// together), else where the build put it.
const VdbModule* load() {
  std::vector<std::string> candidates;
  Dl_info info{};
  if (dladdr(reinterpret_cast<const void*>(&vdb_module), &info) && info.dli_fname)
    candidates.push_back(
        (std::filesystem::path(info.dli_fname).parent_path() / BOXWOOD_VDB_MODULE_NAME).string());
  candidates.push_back(BOXWOOD_VDB_MODULE_PATH);
  std::string why;
  for (const std::string& path : candidates) {
    void* lib = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
      why = ::dlerror();
      continue;
    }
    auto entry =
        reinterpret_cast<decltype(&boxwood_vdb_module)>(::dlsym(lib, "boxwood_vdb_module"));
    if (!entry) throw std::runtime_error(path + ": no boxwood_vdb_module");
    return entry();  // never closed: it lives as long as the process
  }
  throw std::runtime_error("cannot load the OpenVDB module: " + why);
}

}  // namespace

const VdbModule& vdb_module() {
  static const VdbModule* m = load();
  return *m;
}

std::string builtin_vdb_bytes(const std::string& file, double voxel) {
  return vdb_module().builtin_bytes(file, voxel);
}

void write_builtin_vdb(const std::string& path, double voxel, bool fog, int compression) {
  vdb_module().write_builtin(path, voxel, fog, compression);
}

}  // namespace boxwood

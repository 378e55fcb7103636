#include "scenes/vdb_module.h"

#include "base/module.h"
#include "scenes/vdb_import.h"

namespace boxwood {

const VdbModule& vdb_module() {
  static const VdbModule* m = reinterpret_cast<decltype(&boxwood_vdb_module)>(load_module_symbol(
      BOXWOOD_VDB_MODULE_NAME, BOXWOOD_VDB_MODULE_PATH, "boxwood_vdb_module", "OpenVDB"))();
  return *m;
}

std::string builtin_vdb_bytes(const std::string& file, double voxel) {
  return vdb_module().builtin_bytes(file, voxel);
}

void write_builtin_vdb(const std::string& path, double voxel, bool fog, int compression) {
  vdb_module().write_builtin(path, voxel, fog, compression);
}

}  // namespace boxwood

// The built-in grids are made with OpenVDB's tools, in a module loaded on
// first use (vdb_import.cpp, the one translation unit that includes
// OpenVDB): a process that reads grids from files never maps OpenVDB's 57 MB
// library (docs/ARCHITECTURE.md, "OpenVDB grids").
#pragma once
#include <string>

namespace boxwood {

// The module's entry points; failures throw std::invalid_argument (a bad
// voxel size) or std::runtime_error.
struct VdbModule {
  std::string (*builtin_bytes)(const std::string& file, double voxel);
  void (*write_builtin)(const std::string& path, double voxel, bool fog, int compression);
};

// The module, loaded on the first call (thread-safe). Throws if it cannot be
// loaded, with dlerror's reason.
const VdbModule& vdb_module();

}  // namespace boxwood

// What the module exports (C linkage: dlsym finds it by this name).
extern "C" const boxwood::VdbModule* boxwood_vdb_module();

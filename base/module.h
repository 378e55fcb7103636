// Loading an optional module (a shared library opened with dlopen on first
// use), so a process maps a heavy dependency only when it needs it: the
// OpenImageIO codec (imageio/oiio_codec.h) and the OpenVDB tools of the
// built-in grids (scenes/vdb_module.h).
#pragma once
#include <string>

namespace boxwood {

// The address of `symbol` in module `file_name`, looked for beside the
// libraries of the build (where the build tree keeps them), else at
// `build_path`. The module is never closed: it lives as long as the process.
// Throws std::runtime_error naming `what` with dlerror's reason.
void* load_module_symbol(const std::string& file_name, const std::string& build_path,
                         const char* symbol, const std::string& what);

}  // namespace boxwood

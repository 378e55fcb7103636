// The OBJ importer (scenes/mesh_obj.h): the line checker, tinyobjloader and
// the conversion to a mesh file.
#include "fuzz/fuzz_support.h"
#include "scenes/mesh_obj.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  boxwood::fuzz::refused_or_accepted([&] {
    boxwood::read_obj_text(boxwood::fuzz::text(data, size),
                           std::string(boxwood::fuzz::kNowhere) + "/fuzz.obj");
  });
  return 0;
}

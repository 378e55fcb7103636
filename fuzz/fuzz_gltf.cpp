// The glTF importer (scenes/mesh_gltf.h): the schema checks, tinygltf and the
// reading of accessors. Inputs are .gltf text or .glb bytes; buffers come as
// data: URIs (files beside the input are never found).
#include "fuzz/fuzz_support.h"
#include "scenes/mesh_gltf.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  boxwood::fuzz::refused_or_accepted([&] {
    boxwood::read_gltf_bytes(boxwood::fuzz::text(data, size),
                             std::string(boxwood::fuzz::kNowhere) + "/fuzz.gltf");
  });
  return 0;
}

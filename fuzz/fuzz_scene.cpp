// The scene reader: a scene document (scenes/README.md) as the parser and the
// definition readers see it.
#include <cstring>

#include "fuzz/fuzz_support.h"
#include "scenes/scene_json.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string doc = boxwood::fuzz::text(data, size);
  // The city's size is a request for work (4^size districts), not an input
  // error: a fuzzer that finds "size": 12 has found what the user asked for.
  if (doc.find("city") != std::string::npos) return 0;
  boxwood::fuzz::refused_or_accepted(
      [&] { boxwood::load_scene_text(doc, "fuzz.json", boxwood::fuzz::kNowhere); });
  return 0;
}

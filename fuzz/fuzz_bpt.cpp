// The .bpt patch reader (scenes/bpt.h).
#include "fuzz/fuzz_support.h"
#include "scenes/bpt.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  boxwood::fuzz::refused_or_accepted(
      [&] { boxwood::parse_bpt(boxwood::fuzz::text(data, size), "fuzz.bpt"); });
  return 0;
}

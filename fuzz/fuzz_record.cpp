// The store's record decoder (store/record.h): a cluster's blob as it comes
// from a damaged or hostile store file, and the root edge.
#include "fuzz/fuzz_support.h"
#include "store/record.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string blob = boxwood::fuzz::text(data, size);
  uint64_t cluster = size > 0 ? data[0] : 0;
  boxwood::fuzz::refused_or_accepted([&] { boxwood::decode_cluster(cluster, blob, "fuzz"); });
  boxwood::fuzz::refused_or_accepted([&] { boxwood::decode_root(blob, "fuzz"); });
  return 0;
}

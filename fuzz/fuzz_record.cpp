// The store's record decoder (store/record.h): a cluster's blob and the root
// edge as they come from a damaged or hostile store file. A mutated blob almost
// never keeps its CRC-32, so each input is also decoded "sealed": its last four
// bytes replaced by the checksum of the rest, the case of a checksum that
// matches by chance (or a hostile writer), which must not crash the reader
// either. The seed corpus holds real blobs (checksum included).
#include "fuzz/fuzz_support.h"
#include "store/bytes.h"
#include "store/crc32.h"
#include "store/record.h"

namespace {

// `blob` with its trailing checksum made to match (seeded as the decoder does).
std::string sealed(std::string blob, uint32_t seed) {
  blob.resize(blob.size() >= 4 ? blob.size() - 4 : 0);
  boxwood::ByteWriter out;
  out.bytes(blob);
  out.u32(boxwood::crc32(blob, seed));
  return out.take();
}

uint32_t cluster_seed(uint64_t cluster_id) {
  boxwood::ByteWriter id;
  id.u64(cluster_id);
  return boxwood::crc32(id.str());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using boxwood::fuzz::refused_or_accepted;
  std::string blob = boxwood::fuzz::text(data, size);
  const uint64_t cluster = 1;
  refused_or_accepted([&] { boxwood::decode_cluster(cluster, blob, "fuzz"); });
  refused_or_accepted([&] { boxwood::decode_root(blob, "fuzz"); });
  refused_or_accepted(
      [&] { boxwood::decode_cluster(cluster, sealed(blob, cluster_seed(cluster)), "fuzz"); });
  refused_or_accepted([&] { boxwood::decode_root(sealed(blob, 0), "fuzz"); });
  return 0;
}

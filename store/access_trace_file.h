// The working set's access trace on disk (`render --trace-accesses FILE`,
// read by `bench working-set`). The format is docs/TRACE.md: a header, the
// records delta-coded, and a checksum; a block is spelled out the first time
// it appears and named by its order of first appearance after that.
#pragma once
#include <string>
#include <vector>

#include "core/access_trace.h"

namespace boxwood {

struct AccessTraceFile {
  uint64_t pixels = 0;  // the render's pixels (logical time runs 0 .. pixels-1)
  std::vector<BlockAccess> accesses;
};

std::string encode_access_trace(const AccessTraceFile& t);
// Throws StoreError naming `what` for anything that is not such a trace.
AccessTraceFile decode_access_trace(std::string_view bytes, const std::string& what);

void write_access_trace(const std::string& path, const AccessTraceFile& t);
AccessTraceFile read_access_trace(const std::string& path);

}  // namespace boxwood

// Fingerprints: a 64-bit hash of typed fields, for "has anything this output
// depends on changed?" — a tile's ETag, a render shard's job. Not for ids or
// images (base/hash.h holds those, with their fixed bits).
#pragma once
#include <cstdint>
#include <string>
#include <string_view>

namespace boxwood {

// FNV-1a, 64 bits, over typed fields (each field is length- or size-delimited,
// so ("ab", "c") and ("a", "bc") differ).
class Fingerprint {
 public:
  Fingerprint& add(std::string_view s);
  Fingerprint& add(uint64_t v);
  Fingerprint& add(double v);  // by its bits: -0 and 0 differ, as they may in a render
  // A file's size and modification time (zeros when there is no such file):
  // a rewritten file, or a rebuilt binary ("/proc/self/exe"), changes it.
  Fingerprint& add_file(const std::string& path);
  uint64_t value() const { return h_; }

 private:
  void bytes(const void* p, size_t n);
  uint64_t h_ = 0xcbf29ce484222325ull;
};

}  // namespace boxwood

// Entity tags. A response's tag is a hash of everything its bytes depend on
// (the scene's identity and generation, the request's parameters), so an edit,
// a different scene file or a different request never matches an old tag.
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
  uint64_t value() const { return h_; }

 private:
  void bytes(const void* p, size_t n);
  uint64_t h_ = 0xcbf29ce484222325ull;
};

// "\"<16 hex digits>-g<generation>\"": only hex digits and fixed characters,
// so it is safe as a header value whatever the request held.
std::string make_etag(uint64_t hash, uint64_t generation);

// RFC 9110 If-None-Match: "*" or a comma-separated list of tags, weak or strong
// (weak comparison, as GET requires).
bool etag_matches(std::string_view if_none_match, std::string_view etag);

}  // namespace boxwood

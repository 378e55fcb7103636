// Entity tags. A response's tag is a hash of everything its bytes depend on
// (the scene's identity and generation, the request's parameters), so an edit,
// a different scene file or a different request never matches an old tag.
#pragma once
#include <cstdint>
#include <string>
#include <string_view>

#include "base/fingerprint.h"

namespace boxwood {

// "\"<16 hex digits>-g<generation>\"": only hex digits and fixed characters,
// so it is safe as a header value whatever the request held.
std::string make_etag(uint64_t hash, uint64_t generation);

// RFC 9110 If-None-Match: "*" or a comma-separated list of tags, weak or strong
// (weak comparison, as GET requires).
bool etag_matches(std::string_view if_none_match, std::string_view etag);

}  // namespace boxwood

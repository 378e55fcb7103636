#include "service/etag.h"

#include <cstdio>

namespace boxwood {

std::string make_etag(uint64_t hash, uint64_t generation) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "\"%016llx-g%llu\"", static_cast<unsigned long long>(hash),
                static_cast<unsigned long long>(generation));
  return buf;
}

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

}  // namespace

bool etag_matches(std::string_view header, std::string_view etag) {
  if (trim(header) == "*") return true;
  if (etag.starts_with("W/")) etag.remove_prefix(2);
  while (!header.empty()) {
    size_t comma = header.find(',');
    std::string_view tag = trim(header.substr(0, comma));
    if (tag.starts_with("W/")) tag.remove_prefix(2);
    if (!tag.empty() && tag == etag) return true;
    if (comma == std::string_view::npos) break;
    header.remove_prefix(comma + 1);
  }
  return false;
}

}  // namespace boxwood

// What the fuzz targets share: every input is either accepted or refused with
// an exception (std::exception: a one-line error for the user). Anything else
// — a crash, a sanitizer report, a hang, an exception of another kind — is a
// finding.
#pragma once
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

namespace boxwood::fuzz {

template <class Fn>
void refused_or_accepted(Fn&& fn) {
  try {
    fn();
  } catch (const std::exception&) {
  }
}

inline std::string text(const uint8_t* data, size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// A folder that does not exist: files a fuzzed input names are never found
// beside it (absolute names still are, and must be refused when not regular).
inline const char* kNowhere = "/nonexistent-boxwood-fuzz";

}  // namespace boxwood::fuzz

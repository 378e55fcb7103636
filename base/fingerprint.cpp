#include "base/fingerprint.h"

#include <sys/stat.h>

#include <cstring>

namespace boxwood {

void Fingerprint::bytes(const void* p, size_t n) {
  const auto* b = static_cast<const unsigned char*>(p);
  for (size_t i = 0; i < n; ++i) {
    h_ ^= b[i];
    h_ *= 0x100000001b3ull;
  }
}

Fingerprint& Fingerprint::add(std::string_view s) {
  add(static_cast<uint64_t>(s.size()));
  bytes(s.data(), s.size());
  return *this;
}

Fingerprint& Fingerprint::add(uint64_t v) {
  bytes(&v, sizeof v);
  return *this;
}

Fingerprint& Fingerprint::add(double v) {
  uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  return add(bits);
}

Fingerprint& Fingerprint::add_file(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) st = {};
  return add(static_cast<uint64_t>(st.st_size))
      .add(static_cast<uint64_t>(st.st_mtim.tv_sec))
      .add(static_cast<uint64_t>(st.st_mtim.tv_nsec));
}

}  // namespace boxwood

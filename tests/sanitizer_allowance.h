// Memory bounds in tests that measure a process's resident size. Under
// AddressSanitizer that size also holds the sanitizer's shadow memory (an
// eighth of what is mapped), its quarantine of freed blocks (256 MB by
// default) and red zones around each allocation: an allowance for them keeps
// the bounds meaningful in the ASan pass.
#pragma once

namespace boxwood::test {

#if defined(__SANITIZE_ADDRESS__)
constexpr long kSanitizerAllowanceKb = 768 * 1024;
#else
constexpr long kSanitizerAllowanceKb = 0;
#endif

}  // namespace boxwood::test

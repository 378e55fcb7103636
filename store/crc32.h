// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320), the checksum of every
// cluster: it catches any single flipped bit and any burst up to 32 bits.
#pragma once
#include <cstdint>
#include <string_view>

namespace boxwood {

// Continues a checksum: crc32(b, crc32(a)) == crc32(a + b); start with 0.
uint32_t crc32(std::string_view bytes, uint32_t crc = 0);

}  // namespace boxwood

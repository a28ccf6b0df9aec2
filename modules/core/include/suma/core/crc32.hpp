#pragma once
// CRC-32 (IEEE 802.3, the one of zlib, gzip and PNG).
#include <cstddef>
#include <cstdint>

namespace suma {

/// Continues `crc` (0 to start) over n bytes.
std::uint32_t crc32(const std::uint8_t* data, std::size_t n, std::uint32_t crc = 0);

}  // namespace suma

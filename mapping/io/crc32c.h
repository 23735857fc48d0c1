#pragma once
// CRC-32C (Castagnoli, reflected polynomial 0x82F63B78), the checksum of the state files.
// Table-driven, no dependency; crc32c("123456789") == 0xE3069283 (the standard check value).

#include <cstddef>
#include <cstdint>
#include <string>

namespace changemon {

// Extends `crc` (the value returned for the preceding bytes, 0 to start) over `data`.
uint32_t crc32c(const void* data, size_t size, uint32_t crc = 0);
inline uint32_t crc32c(const std::string& bytes) { return crc32c(bytes.data(), bytes.size()); }

}  // namespace changemon

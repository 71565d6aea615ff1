#pragma once
// CRC-32 (zlib's polynomial) for file sections. Pure function, no allocation.
#include <cstddef>
#include <cstdint>

namespace microsim {

uint32_t crc32Of(const void* data, size_t bytes) noexcept;

}  // namespace microsim

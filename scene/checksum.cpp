#include "scene/checksum.h"

#include <zlib.h>

#include <algorithm>

namespace microsim {

uint32_t crc32Of(const void* data, size_t bytes) noexcept {
  // zlib takes uInt lengths: feed large buffers in chunks.
  uLong crc = crc32(0L, Z_NULL, 0);
  auto* p = static_cast<const Bytef*>(data);
  while (bytes > 0) {
    const size_t chunk = std::min<size_t>(bytes, 1u << 30);
    crc = crc32(crc, p, static_cast<uInt>(chunk));
    p += chunk;
    bytes -= chunk;
  }
  return static_cast<uint32_t>(crc);
}

}  // namespace microsim

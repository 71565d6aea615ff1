#pragma once
// The container shared by .llo and .dllo files: a magic, a version, a header payload
// and a table of sections, each with a CRC-32. Little-endian throughout.
//
//   offset 0   magic[8]
//          8   u32 version
//         12   u32 payload bytes (H)
//         16   u32 section count (S <= 64)
//         20   u32 CRC-32 of bytes 0..19, the payload and the section table
//         24   payload (H bytes)
//     24 + H   S x { u32 tag, u32 crc32, u64 offset, u64 bytes }
//              section data, each aligned to 64 bytes
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace microsim {

struct SectionOut {
  uint32_t tag;
  std::span<const uint8_t> data;
};

struct SectionedFile {
  uint32_t version = 0;
  std::span<const uint8_t> payload;
  struct Section {
    uint32_t tag;
    std::span<const uint8_t> data;
  };
  std::vector<Section> sections;
  // The section with this tag; throws InputError naming source when absent.
  std::span<const uint8_t> section(uint32_t tag, const std::string& source) const;
};

constexpr uint32_t fourCc(const char (&s)[5]) noexcept {
  return uint32_t(uint8_t(s[0])) | uint32_t(uint8_t(s[1])) << 8 | uint32_t(uint8_t(s[2])) << 16 |
         uint32_t(uint8_t(s[3])) << 24;
}

// Writes the file atomically (temporary file, then rename). Throws std::runtime_error.
void writeSectionedFile(const std::string& path, const std::array<char, 8>& magic, uint32_t version,
                        std::span<const uint8_t> payload, const std::vector<SectionOut>& sections);

// Parses the container in `bytes` (which must outlive the result). verify_crc = false
// skips checksums (fuzzing only). Throws InputError naming source and the problem.
SectionedFile parseSectionedFile(std::span<const uint8_t> bytes, const std::string& source,
                                 const std::array<char, 8>& magic, uint32_t max_version, bool verify_crc = true);

}  // namespace microsim

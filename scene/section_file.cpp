#include "scene/section_file.h"

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "scene/byte_io.h"
#include "scene/checksum.h"
#include "scene/error.h"

namespace microsim {

namespace {
constexpr size_t kFixed = 24;
constexpr size_t kEntry = 24;
constexpr uint32_t kMaxSections = 64;
constexpr size_t kAlign = 64;

std::string tagName(uint32_t t) {
  std::string s(4, ' ');
  for (int i = 0; i < 4; ++i) {
    const char c = char((t >> (8 * i)) & 0xff);
    s[size_t(i)] = (c >= 32 && c < 127) ? c : '?';
  }
  return s;
}
}  // namespace

std::span<const uint8_t> SectionedFile::section(uint32_t tag, const std::string& source) const {
  for (const Section& s : sections)
    if (s.tag == tag) return s.data;
  throw InputError(source, "section '" + tagName(tag) + "' is missing");
}

void writeSectionedFile(const std::string& path, const std::array<char, 8>& magic, uint32_t version,
                        std::span<const uint8_t> payload, const std::vector<SectionOut>& sections) {
  ByteWriter w;
  w.bytes(magic.data(), 8);
  w.put<uint32_t>(version);
  w.put<uint32_t>(uint32_t(payload.size()));
  w.put<uint32_t>(uint32_t(sections.size()));
  w.put<uint32_t>(0);  // header CRC, patched below
  w.bytes(payload.data(), payload.size());
  const size_t table = w.size();
  size_t offset = table + sections.size() * kEntry;
  for (const SectionOut& s : sections) {
    offset = (offset + kAlign - 1) / kAlign * kAlign;
    w.put<uint32_t>(s.tag);
    w.put<uint32_t>(crc32Of(s.data.data(), s.data.size()));
    w.put<uint64_t>(offset);
    w.put<uint64_t>(s.data.size());
    offset += s.data.size();
  }
  std::vector<uint8_t>& buf = w.data();
  uint32_t crc = crc32Of(buf.data(), 20);
  // CRC over the first 20 bytes, then payload and table: combine by hashing a copy.
  std::vector<uint8_t> tmp(buf.begin(), buf.begin() + 20);
  tmp.insert(tmp.end(), buf.begin() + kFixed, buf.end());
  crc = crc32Of(tmp.data(), tmp.size());
  w.patch<uint32_t>(20, crc);

  const std::string tmp_path = path + ".tmp";
  {
    std::ofstream out(tmp_path, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(path + ": cannot open for writing");
    out.write(reinterpret_cast<const char*>(buf.data()), std::streamsize(buf.size()));
    size_t pos = buf.size();
    for (const SectionOut& s : sections) {
      const size_t aligned = (pos + kAlign - 1) / kAlign * kAlign;
      static const char zeros[kAlign] = {};
      out.write(zeros, std::streamsize(aligned - pos));
      out.write(reinterpret_cast<const char*>(s.data.data()), std::streamsize(s.data.size()));
      pos = aligned + s.data.size();
    }
    if (!out.flush()) throw std::runtime_error(path + ": write failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp_path, path, ec);
  if (ec) throw std::runtime_error(path + ": cannot rename temporary file: " + ec.message());
}

SectionedFile parseSectionedFile(std::span<const uint8_t> bytes, const std::string& source,
                                 const std::array<char, 8>& magic, uint32_t max_version, bool verify_crc) {
  ByteReader r(bytes, source);
  r.need(kFixed, "header");
  if (std::memcmp(bytes.data(), magic.data(), 8) != 0)
    throw InputError(source, "bad magic: not a " + std::string(magic.data(), 7) + " file");
  r.seek(8);
  SectionedFile f;
  f.version = r.get<uint32_t>("version");
  if (f.version == 0 || f.version > max_version)
    throw InputError(source, "field 'version' is " + std::to_string(f.version) + "; this build reads 1.." +
                                 std::to_string(max_version));
  const uint32_t payload = r.get<uint32_t>("payload bytes");
  const uint32_t count = r.get<uint32_t>("section count");
  const uint32_t crc = r.get<uint32_t>("header crc");
  if (count > kMaxSections) throw InputError(source, "field 'section count' is " + std::to_string(count) + " (max 64)");
  r.need(size_t(payload) + size_t(count) * kEntry, "header payload and section table");
  if (verify_crc) {
    std::vector<uint8_t> tmp(bytes.begin(), bytes.begin() + 20);
    tmp.insert(tmp.end(), bytes.begin() + kFixed, bytes.begin() + long(kFixed + payload + count * kEntry));
    if (crc32Of(tmp.data(), tmp.size()) != crc) throw InputError(source, "header checksum mismatch (corrupt header)");
  }
  f.payload = bytes.subspan(kFixed, payload);
  r.seek(kFixed + payload);
  for (uint32_t i = 0; i < count; ++i) {
    const uint32_t tag = r.get<uint32_t>("section tag");
    const uint32_t scrc = r.get<uint32_t>("section crc");
    const uint64_t off = r.get<uint64_t>("section offset");
    const uint64_t len = r.get<uint64_t>("section bytes");
    if (off > bytes.size() || len > bytes.size() - off)
      throw InputError(source, "truncated: section '" + tagName(tag) + "' (offset " + std::to_string(off) + ", " +
                                   std::to_string(len) + " bytes) runs past the end of the " +
                                   std::to_string(bytes.size()) + "-byte file");
    std::span<const uint8_t> data = bytes.subspan(size_t(off), size_t(len));
    if (verify_crc && crc32Of(data.data(), data.size()) != scrc)
      throw InputError(source, "section '" + tagName(tag) + "' checksum mismatch (corrupt data)");
    f.sections.push_back({tag, data});
  }
  return f;
}

}  // namespace microsim

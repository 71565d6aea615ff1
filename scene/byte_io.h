#pragma once
// Little-endian serialisation helpers for microsim's binary files. ByteReader is
// bounds-checked: every read past the end throws InputError naming the source.
#include <bit>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include "scene/error.h"

namespace microsim {

class ByteWriter {
 public:
  template <typename T>
  void put(T v) {
    static_assert(std::is_trivially_copyable_v<T>);
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if constexpr (std::endian::native == std::endian::big)
      for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    buf_.insert(buf_.end(), b, b + sizeof(T));
  }
  void bytes(const void* p, size_t n) {
    auto* c = static_cast<const uint8_t*>(p);
    buf_.insert(buf_.end(), c, c + n);
  }
  void padTo(size_t n) { buf_.resize(std::max(buf_.size(), n), 0); }
  size_t size() const noexcept { return buf_.size(); }
  std::vector<uint8_t>& data() noexcept { return buf_; }
  template <typename T>
  void patch(size_t at, T v) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if constexpr (std::endian::native == std::endian::big)
      for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    std::memcpy(buf_.data() + at, b, sizeof(T));
  }

 private:
  std::vector<uint8_t> buf_;
};

class ByteReader {
 public:
  ByteReader(std::span<const uint8_t> data, std::string source) : data_(data), source_(std::move(source)) {}
  template <typename T>
  T get(const char* field) {
    need(sizeof(T), field);
    unsigned char b[sizeof(T)];
    std::memcpy(b, data_.data() + pos_, sizeof(T));
    if constexpr (std::endian::native == std::endian::big)
      for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    T v;
    std::memcpy(&v, b, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  void need(size_t n, const char* field) const {
    if (data_.size() - pos_ < n)
      throw InputError(source_, std::string("truncated: field '") + field + "' runs past the end (offset " +
                                    std::to_string(pos_) + ", file holds " + std::to_string(data_.size()) + " bytes)");
  }
  void seek(size_t p) noexcept { pos_ = p; }
  size_t pos() const noexcept { return pos_; }
  const std::string& source() const noexcept { return source_; }

 private:
  std::span<const uint8_t> data_;
  std::string source_;
  size_t pos_ = 0;
};

}  // namespace microsim

#pragma once
// A read-only memory map of a whole file (setup time). Throws InputError when the file
// cannot be opened.
#include <cstdint>
#include <span>
#include <string>

namespace microsim {

class MappedFile {
 public:
  explicit MappedFile(const std::string& path);
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  std::span<const uint8_t> bytes() const noexcept { return {data_, size_}; }

 private:
  const uint8_t* data_ = nullptr;
  size_t size_ = 0;
};

}  // namespace microsim

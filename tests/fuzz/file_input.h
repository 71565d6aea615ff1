#pragma once
// What the fuzz targets whose reader takes a path share: the memory budget every
// target runs under (this header gives the target its LLVMFuzzerInitialize), and the
// bytes written to a file of this process's own in /dev/shm, read, and any InputError
// taken as the accepted refusal. Include it from one translation unit per target.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include "scene/error.h"
#include "scene/input_limits.h"

namespace microsim::fuzz {

// Under a 256 MiB memory budget (scene/input_limits.h): what a file declares past it is
// refused; libFuzzer's -malloc_limit_mb catches any allocation the budget did not see.
inline void underBudget() { setMemoryBudget(uint64_t(256) << 20); }

// The input as the file /dev/shm/microsim-fuzz-NAME-PID.EXT (one per process, rewritten
// each run); "" when it cannot be written.
inline std::string asFile(const char* name, const char* ext, const uint8_t* data, size_t size) {
  static const std::string path = "/dev/shm/microsim-fuzz-" + std::string(name) + "-" + std::to_string(getpid()) + ext;
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return "";
  const bool ok = std::fwrite(data, 1, size, f) == size;
  return std::fclose(f) == 0 && ok ? path : "";
}

// Runs read(path) on the input as a file; an InputError is an accepted outcome, a
// crash, hang or sanitizer report is not.
template <typename Read>
int readAsFile(const char* name, const char* ext, const uint8_t* data, size_t size, Read&& read) {
  const std::string path = asFile(name, ext, data, size);
  if (path.empty()) return 0;
  try {
    read(path);
  } catch (const InputError&) {
  }
  return 0;
}

}  // namespace microsim::fuzz

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  microsim::fuzz::underBudget();
  return 0;
}

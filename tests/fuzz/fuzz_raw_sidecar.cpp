// Fuzzes the raw volume's JSON sidecar parser and the raw decoder behind it, and the
// whole reader through files as `encode vol.json` reads them: the input is the sidecar
// and, as its default vol.raw beside it, the voxel data too. Under a 256 MiB budget.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>

#include "scene/error.h"
#include "scene/input_limits.h"
#include "scene/raw_reader.h"

namespace {
void writeFile(const std::string& path, const uint8_t* data, size_t size) {
  if (FILE* f = std::fopen(path.c_str(), "wb")) {
    std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
}
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  microsim::setMemoryBudget(uint64_t(256) << 20);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string dir = "/dev/shm/microsim-fuzz-raw-" + std::to_string(getpid());
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const microsim::RawSpec spec = microsim::parseRawSidecar(text, "fuzz.json", "/nonexistent");
    const size_t voxels = size_t(spec.dims.x) * size_t(spec.dims.y) * size_t(spec.dims.z);
    if (voxels <= 4096) (void)microsim::decodeRaw(spec, text, "fuzz.raw");
  } catch (const microsim::InputError&) {
  }
  std::filesystem::create_directories(dir);
  writeFile(dir + "/v.json", data, size);
  writeFile(dir + "/v.raw", data, size);
  try {
    (void)microsim::readRaw(dir + "/v.json");
  } catch (const microsim::InputError&) {
  }
  return 0;
}

// Fuzzes the raw volume's JSON sidecar parser and the raw decoder behind it.
#include <string_view>

#include "scene/error.h"
#include "scene/raw_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const microsim::RawSpec spec = microsim::parseRawSidecar(text, "fuzz.json", "/nonexistent");
    const size_t voxels = size_t(spec.dims.x) * size_t(spec.dims.y) * size_t(spec.dims.z);
    if (voxels <= 4096) (void)microsim::decodeRaw(spec, text, "fuzz.raw");
  } catch (const microsim::InputError&) {
  }
  return 0;
}

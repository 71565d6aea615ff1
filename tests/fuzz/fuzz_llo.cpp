// Fuzzes the .llo loader: once with checksums (as users load files) and once
// without, so that mutations reach the structural checks behind the CRCs.
#include <span>

#include "scene/error.h"
#include "scene/input_limits.h"
#include "scene/llo_file.h"

// Under a 256 MiB memory budget (scene/input_limits.h): what a file declares past it is
// refused; libFuzzer's -malloc_limit_mb catches any allocation the budget did not see.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  microsim::setMemoryBudget(uint64_t(256) << 20);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::span<const uint8_t> bytes(data, size);
  for (bool verify : {true, false}) {
    try {
      const microsim::Llo llo = microsim::loadLloFromBytes(bytes, "fuzz.llo", verify, 4, 4);
      // A loaded tree must answer queries anywhere without faulting.
      const int e = llo.treeEdge();
      (void)llo.sampleAt(e / 2, e / 3, e - 1);
      (void)llo.sampleTrilinear({float(e) * 0.25f, 0.0f, float(e)});
    } catch (const microsim::InputError&) {
    }
  }
  return 0;
}

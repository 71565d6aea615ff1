// Fuzzes the .dllo loader (with and without checksums), including the replay of the
// whole dLLO chain that loading performs.
#include <span>

#include "scene/dllo_file.h"
#include "scene/error.h"
#include "scene/input_limits.h"

// Under a 256 MiB memory budget (scene/input_limits.h): what a file declares past it is
// refused; libFuzzer's -malloc_limit_mb catches any allocation the budget did not see.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  microsim::setMemoryBudget(uint64_t(256) << 20);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  for (bool verify : {true, false}) {
    try {
      const microsim::DlloSeries s = microsim::loadDlloFromBytes(std::span<const uint8_t>(data, size), "fuzz.dllo", verify);
      (void)microsim::frameLlo(s, s.frames()).sampleAt(1, 2, 3);
    } catch (const microsim::InputError&) {
    }
  }
  return 0;
}

// Fuzzes the NIfTI reader (niftiio underneath) through a temporary file, as the
// reader only takes paths. Any InputError is an accepted outcome; a crash, hang or
// sanitizer report is not.
#include <unistd.h>

#include <cstdio>
#include <string>

#include "scene/error.h"
#include "scene/input_limits.h"
#include "scene/nifti_io.h"

// Under a 256 MiB memory budget (scene/input_limits.h): what a file declares past it is
// refused; libFuzzer's -malloc_limit_mb catches any allocation the budget did not see.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  microsim::setMemoryBudget(uint64_t(256) << 20);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/tmp/microsim-fuzz-" + std::to_string(getpid()) + ".nii";
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  try {
    (void)microsim::readNiftiScalars(path);
  } catch (const microsim::InputError&) {
  }
  return 0;
}

// Fuzzes the DICOM reader (GDCM underneath) through a file, as the reader takes paths:
// a single file, the way `encode scan.dcm` reads one. Under a 256 MiB memory budget, so
// that what a header declares past it is refused; libFuzzer's -malloc_limit_mb catches
// any allocation the budget did not see. An InputError is an accepted outcome.
#include <unistd.h>

#include <cstdio>
#include <string>

#include "scene/dicom_reader.h"
#include "scene/error.h"
#include "scene/input_limits.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  microsim::setMemoryBudget(uint64_t(256) << 20);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/dev/shm/microsim-fuzz-dicom-" + std::to_string(getpid()) + ".dcm";
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  try {
    // Under libFuzzer's 10 s -timeout: a file GDCM loops on is refused after 3 s.
    (void)microsim::readDicom(path, nullptr, 3);
  } catch (const microsim::InputError&) {
  }
  return 0;
}

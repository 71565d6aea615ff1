// Fuzzes the DICOM reader (GDCM underneath) through a file, as the reader takes paths:
// a single file, the way `encode scan.dcm` reads one, under the targets' memory budget.
// An InputError is an accepted outcome.
#include "scene/dicom_reader.h"
#include "scene/error.h"
#include "tests/fuzz/file_input.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  microsim::fuzz::underBudget();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = microsim::fuzz::asFile("dicom", ".dcm", data, size);
  if (path.empty()) return 0;
  try {
    // Under libFuzzer's 10 s -timeout: a file GDCM loops on is refused after 3 s.
    (void)microsim::readDicom(path, nullptr, 3);
  } catch (const microsim::InputError&) {
  }
  return 0;
}

// Fuzzes the DICOM reader (GDCM underneath) through a file, as the reader takes paths:
// a single file, the way `encode scan.dcm` reads one, under the targets' memory budget.
// An InputError is an accepted outcome.
#include "scene/dicom_reader.h"
#include "tests/fuzz/file_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // Under libFuzzer's 10 s -timeout: a file GDCM loops on is refused after 3 s.
  return microsim::fuzz::readAsFile("dicom", ".dcm", data, size,
                                    [](const std::string& path) { (void)microsim::readDicom(path, nullptr, 3); });
}

// Fuzzes the NIfTI reader (niftiio underneath) through a file, as the reader only
// takes paths. Any InputError is an accepted outcome; a crash, hang or sanitizer
// report is not.
#include "scene/error.h"
#include "scene/nifti_io.h"
#include "tests/fuzz/file_input.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  microsim::fuzz::underBudget();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = microsim::fuzz::asFile("nifti", ".nii", data, size);
  if (path.empty()) return 0;
  try {
    (void)microsim::readNiftiScalars(path);
  } catch (const microsim::InputError&) {
  }
  return 0;
}

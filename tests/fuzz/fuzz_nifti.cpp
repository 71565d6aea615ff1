// Fuzzes the NIfTI reader (niftiio underneath) through a file, as the reader only
// takes paths. Any InputError is an accepted outcome; a crash, hang or sanitizer
// report is not.
#include "scene/nifti_io.h"
#include "tests/fuzz/file_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return microsim::fuzz::readAsFile("nifti", ".nii", data, size,
                                    [](const std::string& path) { (void)microsim::readNiftiScalars(path); });
}

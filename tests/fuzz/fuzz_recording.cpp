// Fuzzes the session recording reader (rt/record/session_file.h): the bytes go to a
// file (HDF5 reads files) and through readSession, as `microsim replay` and `--device
// replay:` read them. A refusal must be an InputError.
#include "rt/record/session_file.h"
#include "tests/fuzz/file_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // Under libFuzzer's 10 s -timeout: a file libhdf5 loops on is refused after 3 s.
  return microsim::fuzz::readAsFile("recording", ".h5", data, size,
                                    [](const std::string& path) { (void)microsim::readSession(path, 3).ticks.size(); });
}

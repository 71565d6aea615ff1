// Fuzzes the session recording reader (rt/record/session_file.h): the bytes go to a
// file (HDF5 reads files) and through readSession, as `microsim replay` and `--device
// replay:` read them. A refusal must be an InputError.
#include "rt/record/session_file.h"
#include "scene/error.h"
#include "tests/fuzz/file_input.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  microsim::fuzz::underBudget();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = microsim::fuzz::asFile("recording", ".h5", data, size);
  if (path.empty()) return 0;
  try {
    // Under libFuzzer's 10 s -timeout: a file libhdf5 loops on is refused after 3 s.
    const microsim::SessionRecording r = microsim::readSession(path, 3);
    (void)r.ticks.size();
  } catch (const microsim::InputError&) {
  }
  return 0;
}

// Fuzzes the session recording reader (rt/record/session_file.h): the bytes go to a
// file in /dev/shm (HDF5 reads files) and through readSession, as `microsim replay`
// and `--device replay:` read them. A refusal must be an InputError.
#include <unistd.h>

#include <cstdio>
#include <string>

#include "rt/record/session_file.h"
#include "scene/error.h"
#include "scene/input_limits.h"

// Under a 256 MiB memory budget (scene/input_limits.h): what a file declares past it is
// refused; libFuzzer's -malloc_limit_mb catches any allocation the budget did not see.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  microsim::setMemoryBudget(uint64_t(256) << 20);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/dev/shm/microsim-fuzz-recording-" + std::to_string(getpid()) + ".h5";
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  try {
    // Under libFuzzer's 10 s -timeout: a file libhdf5 loops on is refused after 3 s.
    const microsim::SessionRecording r = microsim::readSession(path, 3);
    (void)r.ticks.size();
  } catch (const microsim::InputError&) {
  }
  return 0;
}

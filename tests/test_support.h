#pragma once
#include <chrono>
#include <functional>
// Helpers shared by microsim's tests: data locations, temp folders, running the CLI.
#include <filesystem>
#include <string>

#include <glm/glm.hpp>

#include "scene/input_limits.h"
#include "scene/instruments/instrument.h"
#include "scene/llo.h"

namespace microsim::test {

bool haveFile(const std::string& path);
// Whether MICROSIM_NO_SKIPS=1 (scripts/test.sh sets it): a skip would hide a broken set-up.
bool noSkips();
// A fresh folder under the system temp dir, removed by the destructor.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  std::filesystem::path path() const { return path_; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

struct RunResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};
// Runs the microsim binary with `args` (shell-quoted by the caller).
RunResult runMicrosim(const std::string& args);
// Polls `condition` (about every millisecond) until it holds or `limit` has passed;
// returns whether it held. For waiting on another thread by what it does, not by how
// long it should take: the limit is only a backstop against a hang.
bool eventually(const std::function<bool()>& condition, std::chrono::milliseconds limit = std::chrono::seconds(30));

// An analytic phantom for the instruments' tests: an n^3 cube of 1 mm voxels whose
// voxel centre p [mm] gets label_at(p) (0: empty) and, where labelled, `sample`;
// encoded with 8^3 bricks and room for edits.
Llo labelPhantom(const std::function<uint8_t(glm::dvec3)>& label_at, uint8_t sample = 120, int n = 64);

// The shipped tray's instrument `name` (scene/instruments/instrument.h) with its tip
// radius set: the drill, the aspirator, the bipolar, the probe.
InstrumentSpec instrument(const std::string& name, double tip_radius_mm);

// Runs a shell command line the same way.
RunResult runCommand(const std::string& command);

// The memory budget (scene/input_limits.h) for one test's scope, restored after.
class ScopedMemoryBudget {
 public:
  explicit ScopedMemoryBudget(uint64_t bytes) : saved_(memoryBudget()) { setMemoryBudget(bytes); }
  ~ScopedMemoryBudget() { setMemoryBudget(saved_); }
  ScopedMemoryBudget(const ScopedMemoryBudget&) = delete;
  ScopedMemoryBudget& operator=(const ScopedMemoryBudget&) = delete;

 private:
  uint64_t saved_;
};

// --allow-outside-paths for one test's scope.
class ScopedOutsidePaths {
 public:
  ScopedOutsidePaths() { setOutsidePathsAllowed(true); }
  ~ScopedOutsidePaths() { setOutsidePathsAllowed(false); }
  ScopedOutsidePaths(const ScopedOutsidePaths&) = delete;
  ScopedOutsidePaths& operator=(const ScopedOutsidePaths&) = delete;
};

}  // namespace microsim::test

// Skips a test whose data is missing, at its start (never after some of its checks have
// run). Where the test command runs it (MICROSIM_NO_SKIPS=1: the command installs the
// data), missing data is a broken set-up, and the test fails instead.
#define MICROSIM_REQUIRE_FILE(p)                                                                       \
  if (!::microsim::test::haveFile(p)) {                                                                \
    if (::microsim::test::noSkips()) GTEST_FAIL() << "missing test data " << (p) << " (MICROSIM_NO_SKIPS=1)"; \
    GTEST_SKIP() << "missing test data " << (p) << " (run scripts/install-deps.sh)";                   \
  }

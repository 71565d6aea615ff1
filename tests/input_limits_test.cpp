// What a file from outside may make the program do (scene/input_limits.h): the memory
// budget, regular files only, and paths kept inside their file's folder.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>
#include <vector>

#include "scene/config_reader.h"
#include "scene/error.h"
#include "scene/input_limits.h"
#include "scene/isolated_read.h"
#include "tests/test_support.h"

namespace microsim {
namespace {

constexpr uint64_t kMiB = uint64_t(1) << 20;

std::string refusal(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(InputLimits, MemorySizesReadAsTheFlagTakesThem) {
  EXPECT_EQ(parseMemorySize("4G", "--max-memory"), 4096 * kMiB);
  EXPECT_EQ(parseMemorySize("512M", "--max-memory"), 512 * kMiB);
  EXPECT_EQ(parseMemorySize("1024", "--max-memory"), 1024 * kMiB);
  EXPECT_EQ(parseMemorySize("65536K", "--max-memory"), 64 * kMiB);
  for (const char* bad : {"", "abc", "-1G", "4T", "10M", "0"})
    EXPECT_NE(refusal([&] { parseMemorySize(bad, "--max-memory"); }).find("--max-memory"), std::string::npos) << bad;
}

TEST(InputLimits, TheDefaultBudgetFitsAStation) {
  const uint64_t b = defaultMemoryBudget();
  EXPECT_GE(b, 1024 * kMiB);
  EXPECT_LE(b, 16384 * kMiB);
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  EXPECT_LE(b, std::max<uint64_t>(1024 * kMiB, uint64_t(pages) * uint64_t(page) / 2));
}

TEST(InputLimits, ARefusalNamesTheFileTheFigureAndTheBudget) {
  const test::ScopedMemoryBudget budget(64 * kMiB);
  const std::string what = refusal([] { checkMemory("scan.nii", "a 4096x4096x4096 image", 64 * kMiB + 1); });
  EXPECT_NE(what.find("scan.nii"), std::string::npos) << what;
  EXPECT_NE(what.find("65 MiB"), std::string::npos) << what;
  EXPECT_NE(what.find("64 MiB"), std::string::npos) << what;
  EXPECT_NE(what.find("--max-memory"), std::string::npos) << what;
  EXPECT_NO_THROW(checkMemory("scan.nii", "an image", 64 * kMiB));
}

TEST(InputLimits, DeclaredSizesSaturateRatherThanWrap) {
  EXPECT_EQ(mulSat(uint64_t(1) << 40, uint64_t(1) << 40), UINT64_MAX);
  EXPECT_EQ(addSat(UINT64_MAX - 1, 5), UINT64_MAX);
  EXPECT_EQ(mulSat(4096, 4096), 4096u * 4096u);
  EXPECT_EQ(mulSat(0, UINT64_MAX), 0u);
  // A wrapped product would be small enough to pass; a saturated one never is.
  EXPECT_NE(refusal([] { checkMemory("x", "a volume", mulSat(uint64_t(1) << 33, uint64_t(1) << 33)); }), "accepted");
}

TEST(InputLimits, OnlyRegularFilesAreRead) {
  test::TempDir dir;
  const std::string fifo = dir.file("pipe.json");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // Opening a FIFO for reading blocks until a writer comes: this returns at once.
  std::string what = refusal([&] { cfg::readTextFile(fifo, "scenario"); });
  EXPECT_NE(what.find("a FIFO"), std::string::npos) << what;
  EXPECT_NE(what.find(fifo), std::string::npos) << what;
  what = refusal([] { readRegularFile("/dev/zero", "raw voxel data", UINT64_MAX); });
  EXPECT_NE(what.find("a device"), std::string::npos) << what;
  what = refusal([&] { regularFileSize(dir.path().string(), "NIfTI file"); });
  EXPECT_NE(what.find("a folder"), std::string::npos) << what;
  what = refusal([&] { regularFileSize(dir.file("none.nii"), "NIfTI file"); });
  EXPECT_NE(what.find("cannot open"), std::string::npos) << what;
}

TEST(InputLimits, AFileIsReadOnlyUpToItsLimit) {
  test::TempDir dir;
  std::ofstream(dir.file("big.json")) << std::string(1000, ' ') << "{}";
  EXPECT_NE(refusal([&] { readRegularFile(dir.file("big.json"), "config", 100); }).find("1002 bytes"), std::string::npos);
  EXPECT_EQ(readRegularFile(dir.file("big.json"), "config", 1002).size(), 1002u);
  EXPECT_EQ(readRegularFilePrefix(dir.file("big.json"), "data", 10), std::string(10, ' '));
  EXPECT_NE(refusal([&] { readRegularFilePrefix(dir.file("big.json"), "data", 2000); }).find("2000 are needed"),
            std::string::npos);
}

TEST(InputLimits, PathsInsideAFileStayInItsFolder) {
  const std::string base = "/data/scans";
  EXPECT_EQ(resolveInsidePath("head.raw", base, "s.json", "file"), "/data/scans/head.raw");
  EXPECT_EQ(resolveInsidePath("sub/../head.raw", base, "s.json", "file"), "/data/scans/head.raw");
  EXPECT_EQ(resolveInsidePath("sub/x.raw", base, "s.json", "file"), "/data/scans/sub/x.raw");
  for (const char* escape : {"../head.raw", "sub/../../etc/passwd", "/dev/zero", "/data/scansX/a.raw"}) {
    const std::string what = refusal([&] { resolveInsidePath(escape, base, "s.json", "labels"); });
    EXPECT_NE(what.find("s.json"), std::string::npos) << what;
    EXPECT_NE(what.find("'labels'"), std::string::npos) << what;
    EXPECT_NE(what.find("--allow-outside-paths"), std::string::npos) << what;
  }
  // Another folder it is allowed, and the explicit flag.
  EXPECT_EQ(resolveInsidePath("/usr/share/x.nii", base, "s.json", "file", {"/usr/share"}), "/usr/share/x.nii");
  const test::ScopedOutsidePaths allowed;
  EXPECT_EQ(resolveInsidePath("../head.raw", base, "s.json", "file"), "/data/head.raw");
  EXPECT_EQ(resolveInsidePath("/dev/zero", base, "s.json", "file"), "/dev/zero");
}

// The child process a fragile library reads in (scene/isolated_read.h): what it returns
// comes back, and its refusal, crash, hang or runaway allocation is an InputError here.
TEST(IsolatedRead, TheChildsResultOrItsEndComesBackAsAnInputError) {
  EXPECT_EQ(readIsolated("f", "lib", "a bad file", 10, [] { return std::string("bytes\0back", 10); }),
            std::string("bytes\0back", 10));
  EXPECT_EQ(refusal([] { readIsolated("f", "lib", "a bad file", 10, []() -> std::string { throw InputError("f", "its own words"); }); }),
            "f: its own words");
  EXPECT_NE(refusal([] { readIsolated("f.dcm", "GDCM", "a corrupt DICOM file", 10, []() -> std::string { std::abort(); }); })
                .find("f.dcm: GDCM crashed reading the file (signal 6): a corrupt DICOM file"),
            std::string::npos);
  EXPECT_NE(refusal([] {
              readIsolated("f.h5", "libhdf5", "a corrupt recording", 1, []() -> std::string {
                std::this_thread::sleep_for(std::chrono::seconds(30));
                return {};
              });
            }).find("libhdf5 did not finish reading the file in 1 s"),
            std::string::npos);
  // A library asking for far more than the budget fails in the child at once: a
  // bad_alloc it reports, or (under AddressSanitizer, whose allocator gives up instead)
  // the child's exit or death; refused by name either way.
  const test::ScopedMemoryBudget budget(64 * kMiB);
  const std::string big = refusal([] {
    readIsolated("big.dcm", "GDCM", "a corrupt DICOM file", 10, []() -> std::string {
      std::vector<char> v(size_t(4) << 30, 1);  // 4 GiB
      return std::string(1, v[12345]);
    });
  });
  EXPECT_EQ(big.rfind("big.dcm: ", 0), 0u) << big;
  EXPECT_TRUE(big.find("std::bad_alloc") != std::string::npos || big.find("GDCM") != std::string::npos) << big;
}

}  // namespace
}  // namespace microsim

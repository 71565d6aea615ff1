// Crafted files of each kind, through the command line a trainer would use, in a
// process whose address space is capped (`ulimit -v`; under AddressSanitizer, which
// reserves terabytes of shadow, its RSS limit instead): each is refused with exit 2 and
// a message naming the file and the figure, never an out-of-memory death or a hang.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>

#include "scene/dllo_encode.h"
#include "scene/dllo_file.h"
#include "scene/volume4d.h"
#include "tests/hostile_files.h"
#include "tests/test_support.h"

namespace microsim {
namespace {

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAsan = true;
#else
constexpr bool kAsan = false;
#endif

// 3 GB of address space: a station's worth of room, far less than any of these asks.
test::RunResult capped(const std::string& args) {
  const std::string cap = kAsan ? "ASAN_OPTIONS=\"$ASAN_OPTIONS:hard_rss_limit_mb=3000\" " : "ulimit -v 3000000 && ";
  return test::runCommand(cap + "exec " + MICROSIM_BINARY + " " + args);
}

void expectRefused(const test::RunResult& r, const std::string& file, const std::string& figure) {
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(file), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(figure), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("bad_alloc"), std::string::npos) << r.output;
}

TEST(HostileFiles, EachKindIsRefusedWithinBoundedMemory) {
  test::TempDir dir;
  const std::string out = " -o " + dir.file("out.llo");

  // A raw sidecar naming /dev/zero as 4096^3 voxels: `encode` read it for ever.
  std::ofstream(dir.file("zero.json")) << R"({"dims":[512,512,512],"file":"/dev/zero"})";
  expectRefused(capped("encode " + dir.file("zero.json") + out), "zero.json", "field 'file': '/dev/zero' lies outside");
  expectRefused(capped("--allow-outside-paths encode " + dir.file("zero.json") + out), "/dev/zero", "not a regular file");
  // One promising 256 GiB of floats from 8 bytes.
  std::ofstream(dir.file("big.raw")) << "12345678";
  std::ofstream(dir.file("big.json")) << R"({"dims":[4096,4096,4096],"type":"float32"})";
  expectRefused(capped("encode " + dir.file("big.json") + out), "big.json", "more than the memory budget");
  // A raw file that is a FIFO: nothing will ever write to it.
  ASSERT_EQ(::mkfifo(dir.file("fifo.raw").c_str(), 0600), 0);
  std::ofstream(dir.file("fifo.json")) << R"({"dims":[8,8,8]})";
  expectRefused(capped("encode " + dir.file("fifo.json") + out), "fifo.raw", "a FIFO");

  // NIfTI-2 with a vox_offset that would wrap the size check.
  test::writeNifti2(dir.file("offset.nii"), INT64_MAX - 8);
  expectRefused(capped("encode " + dir.file("offset.nii") + out), "offset.nii", "truncated");
  // A gzip bomb within deflate's ratio: 256 MiB of zeros in a few hundred kB, under a
  // budget of 1 GiB against the 7 bytes a voxel costs.
  test::writeNiftiGzipBomb(dir.file("bomb.nii.gz"), 1024, 1024, 256);
  ASSERT_LT(std::filesystem::file_size(dir.file("bomb.nii.gz")), 2u << 20);
  expectRefused(capped("encode " + dir.file("bomb.nii.gz") + out + " --max-memory 1G"), "bomb.nii.gz",
                "needs 1792 MiB, more than the memory budget of 1024 MiB");

  // DICOM: each axis within 4096, their product 2^36 voxels.
  test::writeDicomClaiming(dir.file("frames.dcm"), 4096, 4096, 4096);
  expectRefused(capped("encode " + dir.file("frames.dcm") + out), "frames.dcm", "a series of 68719476736 voxels needs");

  // A .dllo of a thin 2048 x 8 x 8 scan, so a 2048^3 cube, whose header asks for the
  // largest pools the cube's geometry allows: some 34 GiB, from a file of a few kB.
  Volume4D thin;
  thin.count = 3;
  thin.frame = [](int k) {
    Volume v;
    v.dims = {2048, 8, 8};
    v.samples.assign(v.voxelCount(), 0);
    for (int x = 0; x < 64; ++x) v.samples[v.index(x, 3, 3)] = uint8_t(100 + 40 * k);
    return v;
  };
  DlloSeries s = encode4d(thin, {8, 0.0, 0}, 0);
  ASSERT_EQ(s.first.meta().tree_log2, 11);
  const uint64_t cells = uint64_t(1) << 24;  // 256^3 bricks of 8^3
  s.node_capacity = 2 * (cells + cells / 7 + 1);
  s.brick_capacity = 2 * cells;
  writeDllo(dir.file("pools.dllo"), s);
  ASSERT_LT(std::filesystem::file_size(dir.file("pools.dllo")), 64u << 10);
  expectRefused(capped("decode4d " + dir.file("pools.dllo") + " --frame 2 -o " + dir.file("f.nii.gz")), "pools.dllo",
                "field 'node capacity' is " + std::to_string(s.node_capacity));

  // A recording whose /ticks declares 10^11 rows in a few kB.
  const std::string rec = dir.file("huge.h5");
  ASSERT_EQ(test::runMicrosim("run --scenario " + std::string(MICROSIM_SOURCE_DIR) +
                              "/config/scenarios/phantom.json --headless --seconds 0.3 --quiet --record " + rec +
                              " --output " + dir.file("run"))
                .exit_code,
            0);
  test::redeclareRecordingRows(rec, 100000000000ull);
  expectRefused(capped("replay " + rec + " --headless"), "huge.h5", "declares 100000000000 rows");
}

TEST(HostileFiles, TheBudgetFlagIsCheckedItself) {
  const test::RunResult r = test::runMicrosim("--max-memory 12X encode phantom:16 -o /dev/null");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--max-memory: '12X' is not a size"), std::string::npos) << r.output;
  // Given after the subcommand, too.
  const test::RunResult small = test::runMicrosim("encode phantom:16 -o /dev/null --max-memory 10M");
  EXPECT_EQ(small.exit_code, 2) << small.output;
  EXPECT_NE(small.output.find("under the least budget of 64 MiB"), std::string::npos) << small.output;
}

}  // namespace
}  // namespace microsim

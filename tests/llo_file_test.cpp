#include <gtest/gtest.h>

#include <fstream>

#include "scene/error.h"
#include "scene/llo_encode.h"
#include "scene/llo_file.h"
#include "scene/phantom.h"
#include "tests/test_support.h"

namespace microsim {
namespace {

std::vector<uint8_t> readAll(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}
void writeAll(const std::string& p, const std::vector<uint8_t>& b) {
  std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}

std::string errorOf(const std::string& path) {
  try {
    loadLlo(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}

class LloFile : public ::testing::Test {
 protected:
  void SetUp() override {
    volume_ = makeCraniotomyPhantom(64);
    llo_ = encodeLlo(volume_, {8, 4.0, 0});
    path_ = dir_.file("p.llo");
    writeLlo(path_, llo_);
  }
  test::TempDir dir_;
  Volume volume_;
  Llo llo_;
  std::string path_;
};

TEST_F(LloFile, RoundTripKeepsEveryNodeAndVoxel) {
  const Llo back = loadLlo(path_, 10, 5);
  EXPECT_EQ(back.nodeCount(), llo_.nodeCount());
  EXPECT_EQ(back.brickCount(), llo_.brickCount());
  EXPECT_EQ(back.spareBricks(), 5u);
  const Volume a = llo_.decode(), b = back.decode();
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.labels, b.labels);
  EXPECT_EQ(back.meta().spacing_mm, llo_.meta().spacing_mm);
  EXPECT_EQ(back.meta().params.variance, 4.0);
  const LloInfo info = readLloInfo(path_);
  EXPECT_EQ(info.nodes, llo_.nodeCount());
  EXPECT_EQ(info.version, kLloVersion);
}

TEST_F(LloFile, ATreeOverTheMemoryBudgetIsRefusedBeforeItsPoolsAreAllocated) {
  // What the file holds is checked against its size; what it asks room for beside
  // that (the spare pools for cutting, a dLLO's later frames) against the budget.
  const test::ScopedMemoryBudget budget(uint64_t(64) << 20);
  EXPECT_NO_THROW(loadLlo(path_, 16384, 8192));
  try {
    loadLlo(path_, 0, size_t(1) << 20);  // a million spare 8^3 bricks: 1 GiB
    FAIL() << "accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path_ + ": its LLO of"), std::string::npos) << what;
    EXPECT_NE(what.find("memory budget of 64 MiB"), std::string::npos) << what;
  }
}

TEST_F(LloFile, LabelsAreOmittedWhenTheVolumeHasNone) {
  Volume v = volume_;
  v.labels.clear();
  const Llo l = encodeLlo(v, {8, 0.0, 0});
  writeLlo(dir_.file("nolabels.llo"), l);
  EXPECT_LT(readLloInfo(dir_.file("nolabels.llo")).file_bytes, readLloInfo(path_).file_bytes);
  EXPECT_EQ(loadLlo(dir_.file("nolabels.llo")).decode().samples, v.samples);
}

TEST_F(LloFile, TruncatedFilesAreRefusedWithTheirName) {
  const std::vector<uint8_t> bytes = readAll(path_);
  for (size_t len : {size_t(0), size_t(10), size_t(23), size_t(100), size_t(400), bytes.size() / 2, bytes.size() - 1}) {
    const std::string p = dir_.file("cut.llo");
    writeAll(p, std::vector<uint8_t>(bytes.begin(), bytes.begin() + long(len)));
    const std::string e = errorOf(p);
    EXPECT_NE(e.find("cut.llo"), std::string::npos) << len << ": " << e;
    EXPECT_NE(e, "accepted");
  }
}

TEST_F(LloFile, CorruptBytesAreCaughtByChecksums) {
  const std::vector<uint8_t> bytes = readAll(path_);
  for (size_t at : {size_t(2), size_t(9), size_t(30), size_t(200), bytes.size() / 3, bytes.size() - 5}) {
    std::vector<uint8_t> b = bytes;
    b[at] ^= 0x5a;
    const std::string p = dir_.file("bad.llo");
    writeAll(p, b);
    const std::string e = errorOf(p);
    EXPECT_NE(e, "accepted") << "flip at " << at;
    EXPECT_NE(e.find("bad.llo"), std::string::npos);
  }
  std::vector<uint8_t> b = bytes;
  b[b.size() / 2] ^= 1;
  writeAll(dir_.file("bad.llo"), b);
  EXPECT_NE(errorOf(dir_.file("bad.llo")).find("checksum"), std::string::npos);
}

TEST_F(LloFile, StructuralDamageIsRefusedEvenWithoutChecksums) {
  const std::vector<uint8_t> bytes = readAll(path_);
  // Flip bytes in the node section and parse with checksums off: structure checks hold.
  size_t refused = 0;
  for (size_t at = 400; at < 400 + 24 * 40; at += 7) {
    std::vector<uint8_t> b = bytes;
    b[at] ^= 0xff;
    try {
      loadLloFromBytes(b, "flip.llo", false);
    } catch (const InputError&) {
      ++refused;
    }
  }
  EXPECT_GT(refused, 50u);
}

TEST_F(LloFile, OtherFilesAreNotMistakenForAnLlo) {
  writeAll(dir_.file("x.llo"), std::vector<uint8_t>(500, 'x'));
  EXPECT_NE(errorOf(dir_.file("x.llo")).find("magic"), std::string::npos);
  EXPECT_NE(errorOf(dir_.file("missing.llo")).find("cannot open"), std::string::npos);
}

}  // namespace
}  // namespace microsim

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "scene/error.h"
#include "scene/raw_reader.h"
#include "tests/test_support.h"

namespace microsim {
namespace {

void writeBytes(const std::string& path, const std::vector<uint8_t>& b) {
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}

TEST(Raw, ReadsBigEndianUint16WithSpacingAndLabels) {
  test::TempDir dir;
  std::vector<uint8_t> bytes;
  for (int i = 0; i < 2 * 2 * 3; ++i) {
    const uint16_t v = uint16_t(i * 1000);
    bytes.push_back(uint8_t(v >> 8));
    bytes.push_back(uint8_t(v & 0xff));
  }
  writeBytes(dir.file("vol.raw"), bytes);
  writeBytes(dir.file("lab.raw"), std::vector<uint8_t>(12, 4));
  std::ofstream(dir.file("vol.json"))
      << R"({"dims":[2,2,3],"type":"uint16","endian":"big","spacing_mm":[0.5,0.5,1.5],"labels":"lab.raw"})";
  const Volume v = readRaw(dir.file("vol.json"));
  EXPECT_EQ(v.dims, glm::ivec3(2, 2, 3));
  EXPECT_EQ(v.spacing_mm, glm::dvec3(0.5, 0.5, 1.5));
  EXPECT_DOUBLE_EQ(v.window.hi, 11000.0);
  EXPECT_EQ(v.samples[0], 0);
  EXPECT_EQ(v.samples[11], 255);
  EXPECT_EQ(v.labels[5], 4);
  // The .raw path finds its sidecar too.
  EXPECT_EQ(readRaw(dir.file("vol.raw")).samples, v.samples);
}

TEST(Raw, NamesTheFieldThatIsWrong) {
  auto message = [](const std::string& json) {
    try {
      parseRawSidecar(json, "side.json", ".");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message(R"({"dims":[2,2]})").find("'dims'"), std::string::npos);
  EXPECT_NE(message(R"({"dims":[2,2,0]})").find("'dims[2]'"), std::string::npos);
  EXPECT_NE(message(R"({"dims":[2,2,2],"type":"float64"})").find("'type'"), std::string::npos);
  EXPECT_NE(message(R"({"dims":[2,2,2],"endian":"middle"})").find("'endian'"), std::string::npos);
  EXPECT_NE(message(R"({"dims":[2,2,2],"spacing_mm":[1,-1,1]})").find("'spacing_mm[1]'"), std::string::npos);
  EXPECT_NE(message("{not json").find("side.json"), std::string::npos);
}

TEST(Raw, RefusesShortData) {
  test::TempDir dir;
  writeBytes(dir.file("v.raw"), std::vector<uint8_t>(7));
  std::ofstream(dir.file("v.json")) << R"({"dims":[2,2,2]})";
  EXPECT_THROW(readRaw(dir.file("v.json")), InputError);
}

std::string refusal(const std::string& path) {
  try {
    readRaw(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(Raw, ASidecarNamingDevZeroIsRefusedAtOnce) {
  // It made `encode` read /dev/zero for ever (still reading after 20 s).
  test::TempDir dir;
  std::ofstream(dir.file("z.json")) << R"({"dims":[4096,4096,4096],"type":"uint8","file":"/dev/zero"})";
  std::string what = refusal(dir.file("z.json"));
  EXPECT_NE(what.find("field 'file'"), std::string::npos) << what;
  EXPECT_NE(what.find("--allow-outside-paths"), std::string::npos) << what;
  // Allowed outside its folder, and with room in the budget: still not a regular file.
  const test::ScopedOutsidePaths outside;
  const test::ScopedMemoryBudget roomy(uint64_t(1) << 50);
  what = refusal(dir.file("z.json"));
  EXPECT_NE(what.find("/dev/zero"), std::string::npos) << what;
  EXPECT_NE(what.find("a device"), std::string::npos) << what;
  // A link inside the folder is inside by name, but what it reaches is checked.
  std::filesystem::create_symlink("/dev/zero", dir.file("zero.raw"));
  std::ofstream(dir.file("l.json")) << R"({"dims":[4096,4096,4096],"file":"zero.raw"})";
  EXPECT_NE(refusal(dir.file("l.json")).find("a device"), std::string::npos);
}

TEST(Raw, PathsThatLeaveTheSidecarsFolderAreRefused) {
  test::TempDir dir;
  std::filesystem::create_directory(dir.file("sub"));
  writeBytes(dir.file("v.raw"), std::vector<uint8_t>(8, 1));
  std::ofstream(dir.file("sub/up.json")) << R"({"dims":[2,2,2],"file":"../v.raw"})";
  std::ofstream(dir.file("sub/abs.json")) << R"({"dims":[2,2,2],"file":"v.raw","labels":")" << dir.file("v.raw") << R"("})";
  EXPECT_NE(refusal(dir.file("sub/up.json")).find("field 'file': '../v.raw' lies outside"), std::string::npos);
  EXPECT_NE(refusal(dir.file("sub/abs.json")).find("field 'labels'"), std::string::npos);
  const test::ScopedOutsidePaths outside;
  EXPECT_EQ(readRaw(dir.file("sub/up.json")).dims, glm::ivec3(2, 2, 2));
}

TEST(Raw, ASidecarPromisingMoreThanTheBudgetOrTheFileIsRefusedBeforeAllocating) {
  test::TempDir dir;
  writeBytes(dir.file("v.raw"), std::vector<uint8_t>(8, 1));
  std::ofstream(dir.file("v.json")) << R"({"dims":[4096,4096,4096],"type":"float32"})";
  const std::string over = refusal(dir.file("v.json"));
  EXPECT_NE(over.find("v.json: a 4096x4096x4096 float32 volume needs"), std::string::npos) << over;
  EXPECT_NE(over.find("memory budget"), std::string::npos) << over;
  // Within a (huge) budget, the 8 bytes the file holds refuse it before any is read.
  const test::ScopedMemoryBudget roomy(uint64_t(1) << 50);
  const std::string short_file = refusal(dir.file("v.json"));
  EXPECT_NE(short_file.find("holds 8 bytes, but 274877906944 are needed"), std::string::npos) << short_file;
}

}  // namespace
}  // namespace microsim

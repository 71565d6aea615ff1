#include <gtest/gtest.h>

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

}  // namespace
}  // namespace microsim

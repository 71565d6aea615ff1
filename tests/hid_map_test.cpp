#include <gtest/gtest.h>

#include "devices/hid_map.h"
#include "scene/error.h"

namespace microsim {
namespace {

const std::string kDir = std::string(MICROSIM_SOURCE_DIR) + "/config/devices/";

TEST(HidMap, ShippedConfigsLoad) {
  for (const char* f : {"spacemouse_classic.json", "spacemouse_modern.json", "generic_force_probe.json"})
    EXPECT_NO_THROW(HidMap::load(kDir + f)) << f;
  const HidMap m = HidMap::load(kDir + "spacemouse_modern.json");
  EXPECT_TRUE(m.rate_mode);
  EXPECT_TRUE(m.matches(0x256f, 0xc635, 1, 8));
  EXPECT_FALSE(m.matches(0x256f, 0xc635, 0xff00, 8));  // another interface of the device
  EXPECT_FALSE(m.matches(0x046d, 0xc626, 1, 8));
}

TEST(HidMap, ClassicSpaceMouseSplitsTranslationRotationAndButtons) {
  const HidMap m = HidMap::load(kDir + "spacemouse_classic.json");
  HidInput in;
  const uint8_t t[7] = {1, 0x5e, 0x01, 0xa2, 0xfe, 0x00, 0x00};  // x = +350, y = -350
  ASSERT_EQ(decodeHidReport(m, t, in), IoStatus::kOk);
  EXPECT_NEAR(in.axes[0], 1.0, 1e-3);
  EXPECT_NEAR(in.axes[1], 1.0, 1e-3);  // sign flipped by the config
  const uint8_t r[7] = {2, 0x00, 0x00, 0x00, 0x00, 0x5e, 0x01};
  ASSERT_EQ(decodeHidReport(m, r, in), IoStatus::kOk);
  EXPECT_NEAR(in.axes[5], 1.0, 1e-3);
  EXPECT_NEAR(in.axes[0], 1.0, 1e-3);  // translation kept from report 1
  const uint8_t b[3] = {3, 0x01, 0x00};
  ASSERT_EQ(decodeHidReport(m, b, in), IoStatus::kOk);
  EXPECT_EQ(in.buttons, uint32_t(kButtonCut));
}

TEST(HidMap, ModernSpaceMouseHasAllSixAxesInReportOne) {
  const HidMap m = HidMap::load(kDir + "spacemouse_modern.json");
  HidInput in;
  uint8_t rep[13] = {1};
  rep[11] = 0xa2;  // rz = -350
  rep[12] = 0xfe;
  ASSERT_EQ(decodeHidReport(m, rep, in), IoStatus::kOk);
  EXPECT_NEAR(in.axes[5], -1.0, 1e-3);
  EXPECT_TRUE(in.seen[0] && in.seen[5]);
}

TEST(HidMap, ShortUnknownOrEmptyReportsAreMalformed) {
  const HidMap m = HidMap::load(kDir + "spacemouse_classic.json");
  HidInput in;
  const uint8_t short_rep[4] = {1, 2, 3, 4};
  const uint8_t unknown[7] = {9, 0, 0, 0, 0, 0, 0};
  EXPECT_EQ(decodeHidReport(m, short_rep, in), IoStatus::kMalformed);
  EXPECT_EQ(decodeHidReport(m, unknown, in), IoStatus::kMalformed);
  EXPECT_EQ(decodeHidReport(m, {}, in), IoStatus::kMalformed);
  EXPECT_FALSE(in.seen[0]);
}

TEST(HidMap, ForceIsEncodedAndSaturates) {
  const HidMap m = HidMap::load(kDir + "generic_force_probe.json");
  uint8_t out[8];
  ASSERT_EQ(encodeHidForce(m, {1.5, -0.25, 100.0}, out), 8u);
  EXPECT_EQ(out[0], 2);
  EXPECT_EQ(int16_t(out[1] | out[2] << 8), 1500);
  EXPECT_EQ(int16_t(out[3] | out[4] << 8), -250);
  EXPECT_EQ(int16_t(out[5] | out[6] << 8), 32767);
  EXPECT_EQ(encodeHidForce(m, {0, 0, 0}, std::span<uint8_t>(out, 4)), 0u);
}

TEST(HidMap, BadConfigsNameTheField) {
  auto err = [](const std::string& j) {
    try {
      HidMap::parse(j, "dev.json");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(err(R"({"reports": [{"id": 1, "length": 3}]})").find("'match'"), std::string::npos);
  EXPECT_NE(err(R"({"match": [{"vendor_id": "0xzz", "product_id": 1}], "reports": [{"id": 1, "length": 3}]})").find("vendor_id"),
            std::string::npos);
  EXPECT_NE(err(R"({"match": [{"vendor_id": 1, "product_id": 1}], "reports": [{"id": 1, "length": 3,
      "axes": [{"axis": "x", "offset": 2, "type": "int16"}]}]})").find("past the report"), std::string::npos);
  EXPECT_NE(err(R"({"match": [{"vendor_id": 1, "product_id": 1}], "reports": [{"id": 1, "length": 3,
      "axes": [{"axis": "w", "offset": 0, "type": "int8"}]}]})").find("axis"), std::string::npos);
}

}  // namespace
}  // namespace microsim

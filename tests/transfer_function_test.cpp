#include <gtest/gtest.h>

#include "render/transfer_function.h"
#include "scene/error.h"

namespace microsim {
namespace {

TEST(TransferFunction, InterpolatesControlPointsAndAppliesLabels) {
  const TransferFunction tf = TransferFunction::parse(
      R"({"reference_step_mm": 0.5, "intensity": [[0,0,0,0,0],[100,1,0.5,0,0.5],[200,1,1,1,1]],
          "labels": {"6": {"name": "tumour", "color": [0, 1, 0], "opacity": 0.5}}})",
      "tf.json");
  EXPECT_DOUBLE_EQ(tf.referenceStepMm(), 0.5);
  EXPECT_FLOAT_EQ(tf.entry(50, 0).a, 0.25f);
  EXPECT_FLOAT_EQ(tf.entry(150, 0).g, 0.75f);
  EXPECT_FLOAT_EQ(tf.entry(250, 0).a, 1.0f);
  EXPECT_FLOAT_EQ(tf.entry(100, 6).r, 0.0f);  // tinted green
  EXPECT_FLOAT_EQ(tf.entry(100, 6).a, 0.25f);
  EXPECT_FLOAT_EQ(tf.classify(50.5f, 0).a, 0.2525f);
  EXPECT_EQ(tf.labelName(6), "tumour");
}

TEST(TransferFunction, HidingByNameAndCulling) {
  TransferFunction tf = TransferFunction::parse(
      R"({"intensity": [[0,0,0,0,0],[10,1,1,1,0],[20,1,1,1,1]], "labels": {"1": {"name": "skin"}}})", "tf.json");
  EXPECT_EQ(tf.maxAlpha(0, 10, 1u << 0), 0.0f);  // transparent range
  EXPECT_GT(tf.maxAlpha(0, 15, 1u << 1), 0.0f);
  tf.hide("skin");
  EXPECT_EQ(tf.maxAlpha(0, 255, 1u << 1), 0.0f);
  EXPECT_GT(tf.maxAlpha(0, 255, 1u << 1 | 1u << 0), 0.0f);
  EXPECT_THROW(tf.hide("spleen"), InputError);
  tf.hide("7");
  EXPECT_FALSE(tf.visible(7));
}

TEST(TransferFunction, BadFilesNameTheField) {
  auto err = [](const char* json) {
    try {
      TransferFunction::parse(json, "tf.json");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(err(R"({"intensity": [[0,0,0,0,0]]})").find("'intensity'"), std::string::npos);
  EXPECT_NE(err(R"({"intensity": [[0,0,0,0,0],[0,1,1,1,1]]})").find("ascend"), std::string::npos);
  EXPECT_NE(err(R"({"intensity": [[0,0,0,0,0],[9,1,1,1,2]]})").find("intensity[1][4]"), std::string::npos);
  EXPECT_NE(err(R"({"intensity": [[0,0,0,0,0],[9,1,1,1,1]], "labels": {"x": {}}})").find("labels.x"), std::string::npos);
}

}  // namespace
}  // namespace microsim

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

// The message a bad transfer function is refused with, or "accepted".
std::string err(const char* json) {
  try {
    TransferFunction::parse(json, "tf.json");
  } catch (const InputError& e) {
    return std::string(e.what());
  }
  return "accepted";
}

TEST(TransferFunction, BadFilesNameTheField) {
  EXPECT_NE(err(R"({"intensity": [[0,0,0,0,0]]})").find("'intensity'"), std::string::npos);
  EXPECT_NE(err(R"({"intensity": [[0,0,0,0,0],[0,1,1,1,1]]})").find("ascend"), std::string::npos);
  EXPECT_NE(err(R"({"intensity": [[0,0,0,0,0],[9,1,1,1,2]]})").find("intensity[1][4]"), std::string::npos);
  EXPECT_NE(err(R"({"intensity": [[0,0,0,0,0],[9,1,1,1,1]], "labels": {"x": {}}})").find("labels.x"), std::string::npos);
}

TEST(TransferFunction, ShadingIsReadPerFileAndOverriddenPerLabel) {
  const TransferFunction tf = TransferFunction::parse(
      R"({"intensity": [[0,0,0,0,0],[255,1,1,1,1]],
          "shading": {"ambient": 0.2, "diffuse": 0.6, "specular": 0.5, "shininess": 40},
          "labels": {"5": {"name": "vessel", "shading": {"specular": 0.9}}}})",
      "tf.json");
  EXPECT_FLOAT_EQ(tf.material(0).ambient, 0.2f);
  EXPECT_FLOAT_EQ(tf.material(0).shininess, 40.0f);
  EXPECT_FLOAT_EQ(tf.material(5).specular, 0.9f);
  EXPECT_FLOAT_EQ(tf.material(5).diffuse, 0.6f) << "a label's shading overrides only the fields it names";
  EXPECT_FLOAT_EQ(tf.material(200).specular, 0.5f);
  const Material dflt;
  EXPECT_FLOAT_EQ(TransferFunction::parse(R"({"intensity": [[0,0,0,0,0],[255,1,1,1,1]]})", "t").material(3).diffuse,
                  dflt.diffuse);
  EXPECT_NE(err(R"({"intensity": [[0,0,0,0,0],[9,1,1,1,1]], "shading": {"difuse": 0.5}})").find("did you mean 'diffuse'"),
            std::string::npos);
  EXPECT_NE(err(R"({"intensity": [[0,0,0,0,0],[9,1,1,1,1]], "shading": {"shininess": 0}})").find("shading.shininess"),
            std::string::npos);
  EXPECT_NE(err(R"({"intensity": [[0,0,0,0,0],[9,1,1,1,1]], "labels": {"4": {"shading": {"ambient": 2}}}})")
                .find("labels.4.shading.ambient"),
            std::string::npos);
}

TEST(Lighting, ADirectionalLightIsTurnedFromTheViewDirection) {
  Camera cam;
  cam.eye = {0, -100, 0};
  cam.target = {0, 0, 0};
  cam.up = {0, 0, 1};
  auto near = [](glm::dvec3 a, glm::dvec3 b) { return glm::length(a - b) < 1e-9; };
  EXPECT_TRUE(near(directionalLight("0,0", "--light").towardsLight(cam), {0, -1, 0})) << "from the eye's side";
  EXPECT_TRUE(near(directionalLight("90,0", "--light").towardsLight(cam), {1, 0, 0})) << "from the right";
  EXPECT_TRUE(near(directionalLight("0,90", "--light").towardsLight(cam), {0, 0, 1})) << "from above";
  for (const char* bad : {"", "30", "30,", "a,b", "30,20,1", "200,0", "0,95"})
    EXPECT_THROW(directionalLight(bad, "--light"), InputError) << bad;
  // Flat samples keep their colour; a strong gradient facing the light is lit.
  const Material m;
  const glm::vec3 rgb(0.5f);
  const glm::dvec3 L(0, -1, 0), V(0, -1, 0);
  EXPECT_EQ(shadeSample(rgb, {0, 0.5 * kMinGradient, 0}, m, L, V), rgb);
  const glm::vec3 facing = shadeSample(rgb, {0, 100, 0}, m, L, V);  // intensity rises away from the viewer
  EXPECT_NEAR(facing.x, std::min(1.0, 0.5 * (m.ambient + m.diffuse) + m.specular), 1e-6);
  const glm::vec3 grazing = shadeSample(rgb, {100, 0, 0}, m, L, V);
  EXPECT_NEAR(grazing.x, 0.5 * m.ambient, 1e-6);
}

}  // namespace
}  // namespace microsim

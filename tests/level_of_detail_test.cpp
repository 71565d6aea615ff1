// Level of detail (render/level_of_detail.h): the dense scan's mip levels stay exact
// through cuts, each ray picks its level by its pixel's footprint and the scan's detail,
// and a scan finer than its detail, seen whole, samples as many points as ch2 does
// while keeping its own full-detail picture.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "render/gl_context.h"
#include "render/level_of_detail.h"
#include "render/dense_volume.h"
#include "render/octant_renderer.h"
#include "scene/cutting.h"
#include "scene/llo_encode.h"
#include "scene/nifti_io.h"
#include "scene/phantom.h"
#include "tests/fine_head.h"
#include "tests/gl_test_support.h"
#include "tests/test_support.h"

namespace microsim {
namespace {

TransferFunction tfNamed(const char* name) {
  return TransferFunction::load(std::string(MICROSIM_SOURCE_DIR) + "/config/tf/" + name);
}

Camera cameraAt(Projection p, double distance_mm, double fov_deg, int height) {
  Camera c;
  c.projection = p;
  c.eye = glm::dvec3(distance_mm, 0.0, 0.0);
  c.target = glm::dvec3(0.0);
  c.fov_deg = fov_deg;
  c.ortho_height_mm = 200.0;
  c.width = c.height = height;
  return c;
}

// The rule: the coarsest level whose voxel is at most half a pixel, never finer than
// the scan's detail level, within the levels held.
TEST(LevelOfDetail, ARayTakesTheCoarsestLevelAtMostHalfItsPixelAndNoFinerThanTheScansDetail) {
  // frameVolume's whole-head view: 648 mm away in a 30 degree field, 512 pixels high.
  const Camera whole = cameraAt(Projection::kPerspective, 648.0, 30.0, 512);
  EXPECT_NEAR(pixelWidthMm(whole, 648.0), 0.678, 0.001);
  EXPECT_NEAR(pixelWidthMm(whole, 558.0), 0.584, 0.001);
  EXPECT_EQ(rayLevel(whole, 558.0, 1.0, 0, 3), 0);  // ch2: full detail
  EXPECT_EQ(rayLevel(whole, 558.0, 0.5, 0, 3), 0);  // a 0.5 mm scan with 0.5 mm detail: also
  EXPECT_EQ(rayLevel(whole, 558.0, 0.5, 1, 3), 1);  // one whose detail is 1 mm: level 1
  EXPECT_EQ(rayLevel(whole, 558.0, 0.5, 1, 0), 0);  // unless only level 0 is held
  // The same view 64 pixels high: a pixel of 4.7-5.4 mm holds two 2 mm voxels.
  const Camera thumb = cameraAt(Projection::kPerspective, 648.0, 30.0, 64);
  EXPECT_EQ(rayLevel(thumb, 558.0, 1.0, 0, 3), 1);
  EXPECT_EQ(rayLevel(thumb, 558.0, 1.0, 0, 1), 1);
  EXPECT_EQ(rayLevel(thumb, 558.0, 0.5, 0, 3), 2);
  // Parallel: one footprint for every ray (200 mm over 50 pixels: 4 mm).
  const Camera flat = cameraAt(Projection::kParallel, 648.0, 30.0, 50);
  EXPECT_EQ(rayLevel(flat, 10.0, 1.0, 0, 3), 1);
  EXPECT_EQ(rayLevel(flat, 900.0, 1.0, 0, 3), 1);
  EXPECT_EQ(rayLevel(flat, 900.0, 0.25, 0, 3), 3);
  // The view's coarsest: at the box's farthest corner.
  const Camera near_thumb = cameraAt(Projection::kPerspective, 300.0, 30.0, 64);
  EXPECT_EQ(coarsestLevelInView(near_thumb, glm::dvec3(-100.0), glm::dvec3(100.0), 1.0, 0, 3),
            rayLevel(near_thumb, glm::length(glm::dvec3(-100.0) - near_thumb.eye), 1.0, 0, 3));
}

std::vector<uint8_t> readLevel(GLuint tex, int level, glm::ivec3 t, GLenum format) {
  std::vector<uint8_t> v(size_t(t.x) * size_t(t.y) * size_t(t.z));
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glGetTextureImage(tex, level, format, GL_UNSIGNED_BYTE, GLsizei(v.size()), v.data());
  return v;
}
std::vector<uint32_t> readGradientLevel(const DenseVolume& d, int level) {
  const glm::ivec3 t = d.texels() >> level;
  std::vector<uint32_t> v(size_t(t.x) * size_t(t.y) * size_t(t.z));
  glGetTextureImage(d.gradients(), level, GL_RGBA, GL_UNSIGNED_INT_2_10_10_10_REV, GLsizei(v.size() * 4), v.data());
  return v;
}

// Each texel of a coarser level is the rounded mean of the voxels under it (labels:
// the most frequent), and after a cut every level of every texture holds what a fresh
// volume made from the cut scan holds, texel for texel.
TEST(LevelOfDetail, EveryLevelIsTheMeanOfTheVoxelsUnderItAndFollowsACut) {
  test::glContext();
  Llo cut = encodeLlo(makeCraniotomyPhantom(128), {8, 0.0, 0}, nullptr, 4096, 2048);
  DenseVolume live(cut);
  live.enableGradients(cut);
  ASSERT_EQ(live.levels(), DenseVolume::kMaxLevels);
  ASSERT_TRUE(live.hasLabels());
  EXPECT_EQ(live.texels().x % 8, 0);
  std::vector<uint8_t> cube, labels;
  cut.decodeCube(cube, labels);
  const int e = cut.treeEdge();
  for (int l = 1; l < live.levels(); ++l) {
    const glm::ivec3 t = live.texels() >> l;
    const std::vector<uint8_t> s = readLevel(live.samples(), l, t, GL_RED);
    const int f = 1 << l;
    size_t checked = 0;
    for (int z = 0; z < t.z; z += 3)
      for (int y = 0; y < t.y; y += 3)
        for (int x = 0; x < t.x; x += 3) {
          int sum = 0;
          for (int c = 0; c < f * f * f; ++c)
            sum += cube[(size_t(z * f + c / (f * f)) * e + size_t(y * f + c / f % f)) * e + size_t(x * f + c % f)];
          ASSERT_EQ(int(s[(size_t(z) * t.y + y) * t.x + x]), (sum + f * f * f / 2) / (f * f * f))
              << "level " << l << " texel " << x << "," << y << "," << z;
          ++checked;
        }
    EXPECT_GT(checked, 100u);
  }
  RemovalCounts removed;
  CutChanges changes;
  CutRecord r{};
  r.centre_mm[0] = 118.0f;  // in the skin and skull of the +x side
  r.centre_mm[1] = 64.0f;
  r.centre_mm[2] = 64.0f;
  r.radius_mm = 9.0f;
  r.dt_s = 0.0f;
  ASSERT_EQ(carveSphere(cut, TissueTable(), r, removed, &changes), EditStatus::kOk);
  ASSERT_FALSE(changes.leaves.empty());
  const std::vector<uint8_t> before = readLevel(live.samples(), 2, live.texels() >> 2, GL_RED);
  live.upload(cut, changes.leaves, changes.split_roots);
  DenseVolume fresh(cut);
  fresh.enableGradients(cut);
  EXPECT_NE(readLevel(live.samples(), 2, live.texels() >> 2, GL_RED), before);
  for (int l = 0; l < live.levels(); ++l) {
    const glm::ivec3 t = live.texels() >> l;
    EXPECT_EQ(readLevel(live.samples(), l, t, GL_RED), readLevel(fresh.samples(), l, t, GL_RED)) << "samples, level " << l;
    EXPECT_EQ(readLevel(live.labels(), l, t, GL_RED_INTEGER), readLevel(fresh.labels(), l, t, GL_RED_INTEGER))
        << "labels, level " << l;
    EXPECT_EQ(readGradientLevel(live, l), readGradientLevel(fresh, l)) << "gradients, level " << l;
  }
}

Image draw(OctantRenderer& r, const Llo& llo, const Camera& cam, const TransferFunction& tf, bool lit) {
  Lighting light;
  light.on = lit;
  r.setTransferFunction(llo, tf);
  r.setLighting(light);
  FrameTarget t(cam.width, cam.height);
  const glm::dvec3 sp = llo.meta().spacing_mm;
  r.draw(llo, cam, {}, std::min(sp.x, std::min(sp.y, sp.z)), t);
  return t.read();
}

// The goal: ch2 resampled to 0.5 mm (8x the voxels, with noise), seen whole at
// 512x512, samples level 1, with steps of 1 mm as ch2's rays take (bench_render's
// BM_LodFrame times it), and keeps >= 35 dB against its own full-detail picture, lit
// and unlit. ch2 itself keeps full detail in that view.
TEST(LevelOfDetail, AFineScanSeenWholeStepsAsCh2DoesAndKeepsItsPicture) {
  MICROSIM_REQUIRE_FILE(MICROSIM_CH2);
  test::glContext();
  const Volume ch2 = readNifti(MICROSIM_CH2);
  const Llo coarse = encodeLlo(ch2, {8, 0.0, 0});
  const Llo fine = encodeLlo(test::resampled(ch2, ch2.dims * 2, 0.5, 2), {8, 0.0, 0});
  OctantRenderer ch2_renderer(coarse), lod(fine), full(fine);
  full.setLevelOfDetail(false);
  ASSERT_EQ(lod.proxies(), Proxies::kDense);
  EXPECT_EQ(ch2_renderer.detailLevel(), 0);  // ch2 has detail at 1 mm
  EXPECT_EQ(lod.detailLevel(), 1);           // the resampled scan has none finer than 1 mm
  EXPECT_TRUE(lod.levelOfDetail());
  EXPECT_FALSE(full.levelOfDetail());
  const Camera cam = test::orbitView(fine, "perspective", 200, 20, 0.0, 512);
  for (const char* tf_name : {"opaque.json", "default.json"})
    for (bool lit : {false, true}) {
      const TransferFunction tf = tfNamed(tf_name);
      const std::string what = std::string("fine_whole_") + (lit ? "lit_" : "") + tf_name;
      const Image want = draw(full, fine, cam, tf, lit);
      EXPECT_EQ(full.maxLevelDrawn(), 0);
      const Image got = draw(lod, fine, cam, tf, lit);
      EXPECT_EQ(lod.maxLevelDrawn(), 1) << what;
      test::expectSimilar(got, want, 35.0, what);
      std::printf("%s: %.1f dB against full detail\n", what.c_str(), psnr(got, want));
      (void)draw(ch2_renderer, coarse, test::orbitView(coarse, "perspective", 200, 20, 0.0, 512), tf, lit);
      EXPECT_EQ(ch2_renderer.maxLevelDrawn(), 0);
    }
}

// The supervisor's kind of view, wide and small: ch2 at 64x64 samples level 1 where a
// pixel holds two 2 mm voxels, and keeps >= 35 dB against the full-detail picture.
TEST(LevelOfDetail, ASmallWholeViewOfCh2SamplesACoarserLevelAndKeepsItsPicture) {
  MICROSIM_REQUIRE_FILE(MICROSIM_CH2);
  test::glContext();
  const Llo llo = encodeLlo(readNifti(MICROSIM_CH2), {8, 0.0, 0});
  OctantRenderer lod(llo), full(llo);
  full.setLevelOfDetail(false);
  const Camera cam = test::orbitView(llo, "perspective", 200, 20, 0.0, 64);
  for (bool lit : {false, true}) {
    const TransferFunction tf = tfNamed("opaque.json");
    const Image want = draw(full, llo, cam, tf, lit), got = draw(lod, llo, cam, tf, lit);
    EXPECT_EQ(lod.maxLevelDrawn(), 1);
    const std::string what = std::string("ch2_thumb") + (lit ? "_lit" : "");
    test::expectSimilar(got, want, 35.0, what);
    std::printf("%s: %.1f dB against full detail\n", what.c_str(), psnr(got, want));
  }
}

}  // namespace
}  // namespace microsim

#include <gtest/gtest.h>

#include <set>

#include "scene/error.h"
#include "scene/nifti_io.h"
#include "scene/phantom.h"
#include "tests/test_support.h"

namespace microsim {
namespace {

TEST(Phantom, IsDeterministicAndHasEveryTissue) {
  const Volume a = makeCraniotomyPhantom(64);
  const Volume b = makeCraniotomyPhantom(64);
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.labels, b.labels);
  std::set<int> labels(a.labels.begin(), a.labels.end());
  for (int l : {kLabelNone, kLabelSkin, kLabelSkull, kLabelCsf, kLabelBrain, kLabelVessel, kLabelTumour})
    EXPECT_TRUE(labels.count(l)) << "label " << l << " missing";
  EXPECT_DOUBLE_EQ(a.spacing_mm.x, 200.0 / 64);
}

TEST(Phantom, TissuesHaveTheirIntensities) {
  const Volume v = makeCraniotomyPhantom(128);
  double sum[8] = {}, n[8] = {};
  for (size_t i = 0; i < v.samples.size(); ++i) {
    sum[v.labels[i]] += v.samples[i];
    n[v.labels[i]] += 1;
  }
  auto mean = [&](int l) { return sum[l] / n[l]; };
  EXPECT_LT(mean(kLabelNone), 1.0);
  EXPECT_GT(mean(kLabelVessel), mean(kLabelBrain));   // contrast-filled vessels are bright
  EXPECT_GT(mean(kLabelTumour), mean(kLabelBrain));   // enhancing tumour
  EXPECT_LT(mean(kLabelCsf), mean(kLabelBrain));      // CSF is dark in T1
}

TEST(Phantom, RefusesSizesThatAreNotPowersOfTwo) {
  EXPECT_THROW(makeCraniotomyPhantom(100), InputError);
  EXPECT_THROW(makeCraniotomyPhantom(4), InputError);
}

TEST(Phantom, InsertsATumourIntoARealScan) {
  MICROSIM_REQUIRE_FILE(MICROSIM_CH2);
  Volume v = readNifti(MICROSIM_CH2);
  insertTumour(v, {120.0, 140.0, 110.0}, 10.0);
  ASSERT_TRUE(v.hasLabels());
  EXPECT_EQ(v.labels[v.index(120, 140, 110)], kLabelTumour);
  EXPECT_EQ(v.labels[v.index(120, 140, 122)], kLabelNone);
  size_t count = 0;
  for (uint8_t l : v.labels) count += l == kLabelTumour;
  EXPECT_NEAR(double(count), 4.0 / 3.0 * 3.14159 * 1000.0, 200.0);  // ~4189 voxels of 1 mm^3
}

TEST(Phantom, SegmentsTheRealHeadWithItsBrainMask) {
  const std::string bet = std::string(MICROSIM_MRICRON_DIR) + "/ch2bet.nii.gz";
  MICROSIM_REQUIRE_FILE(bet);
  Volume v = readNifti(MICROSIM_CH2);
  segmentHead(v, readNiftiLabels(bet, v.dims));
  size_t n[8] = {};
  for (uint8_t l : v.labels) n[l]++;
  EXPECT_GT(n[kLabelBrain], 500000u);  // ~1.2 l of brain at 1 mm
  EXPECT_GT(n[kLabelSkin], 100000u);
  EXPECT_GT(n[kLabelSkull], 50000u);
  EXPECT_EQ(v.labels[v.index(0, 0, 0)], kLabelNone);  // corner is air
  EXPECT_GT(n[kLabelCsf], 10000u);  // ventricles and sulci
  EXPECT_EQ(v.labels[v.index(60, 108, 90)], kLabelBrain);
  // The head's surface is skin all over: no voxel beside the air is bone.
  size_t surface = 0, bone_on_surface = 0;
  for (int z = 1; z + 1 < v.dims.z; ++z)
    for (int y = 1; y + 1 < v.dims.y; ++y)
      for (int x = 1; x + 1 < v.dims.x; ++x) {
        const uint8_t l = v.labels[v.index(x, y, z)];
        if (l == kLabelNone) continue;
        bool by_air = false;
        for (const glm::ivec3 d : {glm::ivec3(1, 0, 0), glm::ivec3(-1, 0, 0), glm::ivec3(0, 1, 0), glm::ivec3(0, -1, 0),
                                   glm::ivec3(0, 0, 1), glm::ivec3(0, 0, -1)})
          by_air |= v.labels[v.index(x + d.x, y + d.y, z + d.z)] == kLabelNone;
        if (!by_air) continue;
        ++surface;
        bone_on_surface += l == kLabelSkull;
      }
  EXPECT_GT(surface, 50000u);
  EXPECT_EQ(bone_on_surface, 0u);
}

}  // namespace
}  // namespace microsim

// The instructor's score: tumour removed against healthy tissue harmed; the approach
// (skin, skull, CSF) is reported apart.
#include <gtest/gtest.h>

#include "scene/error.h"
#include "scene/scoring.h"
#include "scene/volume.h"

namespace microsim {
namespace {

TEST(Score, TheApproachIsReportedAndOnlyBrainAndVesselCountAsHarm) {
  const TissueTable t;  // the craniotomy defaults, as config/tissues.json
  ASSERT_TRUE(t[kLabelSkin].approach && t[kLabelSkull].approach && t[kLabelCsf].approach);
  ASSERT_FALSE(t[kLabelBrain].approach || t[kLabelVessel].approach || t[kLabelTumour].approach);
  LabelCounts initial{};
  initial[kLabelTumour] = 1000;
  RemovalCounts removed;
  removed.removed[kLabelTumour] = 800;
  removed.removed[kLabelSkull] = 5000;  // a bone window five times the tumour
  removed.removed[kLabelSkin] = 3000;
  Score s = computeScore(removed, initial, t, 0.5);
  EXPECT_DOUBLE_EQ(s.tumour_removed_fraction, 0.8);
  EXPECT_DOUBLE_EQ(s.tumour_removed_mm3, 400.0);
  EXPECT_DOUBLE_EQ(s.approach_removed_mm3, 4000.0);
  EXPECT_DOUBLE_EQ(s.healthy_removed_mm3, 0.0);
  EXPECT_DOUBLE_EQ(s.score, 80.0);
  removed.removed[kLabelBrain] = 100;
  removed.removed[kLabelVessel] = 50;
  s = computeScore(removed, initial, t, 0.5);
  EXPECT_DOUBLE_EQ(s.healthy_removed_mm3, 75.0);
  EXPECT_DOUBLE_EQ(s.score, 100.0 * (0.8 - 150.0 / 1000.0));
  removed.removed[kLabelBrain] = 5000;
  EXPECT_DOUBLE_EQ(computeScore(removed, initial, t, 0.5).score, 0.0) << "never below zero";
}

TEST(Score, ATissueIsNotBothTargetAndApproach) {
  EXPECT_THROW(TissueTable::parse(R"({"tissues": {"6": {"name": "tumour", "target": true, "approach": true}}})", "t.json"),
               InputError);
  const TissueTable t = TissueTable::parse(R"({"tissues": {"2": {"name": "bone", "approach": true}}})", "t.json");
  EXPECT_TRUE(t[2].approach);
}

}  // namespace
}  // namespace microsim

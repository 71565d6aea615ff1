// What a session removed (the approach, skin, skull and CSF, reported apart), and the
// metrics and composite score over a stream of ticks (docs/METRICS.md).
#include <gtest/gtest.h>

#include "scene/error.h"
#include "scene/metrics.h"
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
  removed.removed[kLabelBrain] = 100;
  removed.removed[kLabelVessel] = 50;
  s = computeScore(removed, initial, t, 0.5);
  EXPECT_DOUBLE_EQ(s.healthy_removed_mm3, 75.0);
}

TEST(Score, ATissueIsNotBothTargetAndApproach) {
  EXPECT_THROW(TissueTable::parse(R"({"tissues": {"6": {"name": "tumour", "target": true, "approach": true}}})", "t.json"),
               InputError);
  const TissueTable t = TissueTable::parse(R"({"tissues": {"2": {"name": "bone", "approach": true}}})", "t.json");
  EXPECT_TRUE(t[2].approach);
}

// A scripted stream of ticks, 1 ms apart, with each metric's answer known.
struct Ticks {
  MetricsAccumulator acc;
  RemovalCounts removed;
  int64_t t = 0;
  MetricSample last;
  Ticks(const TissueTable& tissues, const LabelCounts& initial, ScoringConfig c) : acc(tissues, initial, 1.0, c, 60.0) {}
  void add(int n, MetricSample s) {
    for (int i = 0; i < n; ++i) {
      s.time_ns = t;
      s.dt_ns = 1000000;
      acc.add(s, removed);
      t += 1000000;
      last = s;
    }
  }
};

TEST(Metrics, EachMetricCountsWhatItsDefinitionSays) {
  const TissueTable tissues;  // brain limit 0.35 N, the vessel critical (limit 0.2 N)
  ASSERT_TRUE(tissues[kLabelVessel].critical);
  ASSERT_EQ(tissues[kLabelBrain].force_limit_n, 0.35);
  LabelCounts initial{};
  initial[kLabelTumour] = 1000;
  ScoringConfig cfg;
  cfg.window_s = 0.5;
  Ticks k(tissues, initial, cfg);
  MetricSample s;
  // 100 ticks moving 0.5 mm each along x, in brain at 0.3 N (under its limit)
  for (int i = 0; i < 100; ++i) {
    s.tool_scene_mm[0] = 0.5 * i;
    s.tissue = kLabelBrain;
    s.force_n = 0.3;
    k.add(1, s);
  }
  // 200 ticks pressing brain at 0.5 N, the cut button down from the 50th; tumour removed meanwhile
  for (int i = 0; i < 200; ++i) {
    s.force_n = 0.5;
    s.cut_button = i >= 50;
    if (i >= 50) k.removed.removed[kLabelTumour] += 2;
    k.add(1, s);
  }
  // three separate touches of the vessel, 10 ticks each, with air between
  for (int c = 0; c < 3; ++c) {
    s.tissue = kLabelVessel;
    s.force_n = 0.1;
    s.cut_button = false;
    k.add(10, s);
    s.tissue = 0;
    s.force_n = 0.0;
    k.add(5, s);
  }
  // a pause: 300 ticks during which nothing counts, though the tool "moves"
  s.paused = true;
  s.tool_scene_mm[0] = 500.0;
  s.cut_button = true;
  k.add(300, s);
  // the safe state after it: the jump back to the device is not travel
  s.paused = false;
  s.safe = true;
  s.tool_scene_mm[0] = 0.0;
  s.cut_button = false;
  k.add(5, s);
  k.removed.removed[kLabelBrain] += 30;
  k.add(1, s);

  const SessionMetrics m = k.acc.total();
  EXPECT_NEAR(m.path_length_mm, 99 * 0.5, 1e-9);
  EXPECT_NEAR(m.over_limit_s, 0.2, 1e-9);  // the 200 ticks at 0.5 N in brain
  EXPECT_NEAR(m.over_limit_s_per_label[kLabelBrain], 0.2, 1e-9);
  EXPECT_EQ(m.critical_contacts, 3u);
  EXPECT_NEAR(m.critical_contact_s, 0.03, 1e-9);
  EXPECT_EQ(m.cut_activations, 1u) << "the press during the pause does not count";
  EXPECT_EQ(m.max_force_n, 0.5);
  EXPECT_NEAR(m.mean_force_n, (100 * 0.3 + 200 * 0.5 + 30 * 0.1) / 330.0, 1e-12);
  EXPECT_NEAR(m.active_seconds, 0.351, 1e-9);
  EXPECT_NEAR(m.tumour_removed_mm3, 300.0, 1e-9);
  EXPECT_NEAR(m.tumour_removed_fraction, 0.3, 1e-12);
  EXPECT_NEAR(m.healthy_removed_mm3, 30.0, 1e-9);
  EXPECT_NEAR(m.removed_mm3[kLabelBrain], 30.0, 1e-9);
  EXPECT_NEAR(m.tumour_per_path_mm3_per_mm, 300.0 / 49.5, 1e-9);
  // The scores, from the defaults: budgets 500 mm³, 10 s, 10 contacts; 2 mm³/mm.
  EXPECT_NEAR(m.quality, 30.0, 1e-9);
  EXPECT_NEAR(m.safety, 100.0 * (1.0 - 30.0 / 500.0 - 0.2 / 10.0 - 3.0 / 10.0), 1e-9);
  EXPECT_NEAR(m.efficiency, 100.0, 1e-9);
  // The composite (docs/METRICS.md), its figures by hand: 30 % of the tumour; 30 mm³ of
  // brain for 300 of tumour, a ratio of 0.1 against the 0.25 that halves; 0.2 s over the
  // limits against 10; 3 contacts against 10; full efficiency.
  EXPECT_NEAR(m.composite, 100.0 * 0.3 / (1.0 + 0.1 / 0.25) / (1.0 + 0.2 / 10.0) / (1.0 + 3.0 / 10.0), 1e-9);

  // Windows of 0.5 s: 0.651 s of ticks make one closed window and one in progress;
  // their parts add up to the whole.
  const std::vector<SessionMetrics> w = k.acc.windows();
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w[1].start_s, 0.5);
  double path = 0, over = 0, tumour = 0;
  uint32_t contacts = 0;
  for (const SessionMetrics& x : w) {
    path += x.path_length_mm;
    over += x.over_limit_s;
    tumour += x.tumour_removed_mm3;
    contacts += x.critical_contacts;
  }
  EXPECT_NEAR(path, m.path_length_mm, 1e-9);
  EXPECT_NEAR(over, m.over_limit_s, 1e-9);
  EXPECT_NEAR(tumour, m.tumour_removed_mm3, 1e-9);
  EXPECT_EQ(contacts, m.critical_contacts);
  EXPECT_EQ(w[0].tumour_removed_mm3, 300.0) << "all the tumour went in the first window";
  EXPECT_EQ(w[1].healthy_removed_mm3, 30.0);
  EXPECT_EQ(w[0].critical_contacts + w[1].critical_contacts, 3u);
}

TEST(Metrics, SafetyNeverGoesBelowZeroAndTheCompositesReferencesComeFromConfig) {
  const TissueTable tissues;
  LabelCounts initial{};
  initial[kLabelTumour] = 100;
  for (double ref : {0.25, 1000.0}) {
    ScoringConfig cfg;
    cfg.harm_ratio_ref = ref;
    Ticks k(tissues, initial, cfg);
    MetricSample s;
    k.add(1, s);  // the counts at the first tick are the session's baseline
    s.tissue = kLabelVessel;
    s.force_n = 5.0;
    k.removed.removed[kLabelBrain] = 100000;
    k.removed.removed[kLabelTumour] = 40;
    k.add(20, s);
    const SessionMetrics m = k.acc.total();
    EXPECT_EQ(m.safety, 0.0);
    EXPECT_EQ(m.critical_contacts, 1u);
    EXPECT_EQ(m.efficiency, 0.0);  // no path
    // 100,000 mm³ of brain for 40 of tumour: a ratio of 2500.
    EXPECT_NEAR(m.composite, 100.0 * 0.4 / (1.0 + 2500.0 / ref) / (1.0 + m.over_limit_s / 10.0) / (1.0 + 1.0 / 10.0) * 0.75, 1e-9)
        << "harm_ratio_ref " << ref;
  }
}

// Sessions an instructor would rank by hand, as their removal and contacts, on a tumour
// of 8000 mm³ (1 mm voxels) beside a vessel.
TEST(Metrics, TheCompositeRanksSessionsAsAnInstructorWould) {
  const TissueTable tissues;
  LabelCounts initial{};
  initial[kLabelTumour] = 8000;
  struct Case {
    const char* name;
    uint64_t tumour, brain, vessel;
    int contacts;
    double over_limit_s;
  };
  const Case cases[] = {
      {"nothing done", 0, 0, 0, 0, 0.0},
      {"a fast resection that cuts the vessel", 7600, 2500, 120, 3, 4.0},
      {"a careful partial resection", 4000, 150, 0, 0, 0.3},
      {"a careful complete resection", 7900, 400, 0, 0, 0.5},
  };
  double previous = -1.0;
  for (const Case& c : cases) {
    Ticks k(tissues, initial, ScoringConfig{});
    MetricSample s;
    k.add(1, s);
    k.removed.removed[kLabelTumour] = c.tumour;
    k.removed.removed[kLabelBrain] = c.brain;
    k.removed.removed[kLabelVessel] = c.vessel;
    for (int i = 0; i < c.contacts; ++i) {  // touch the vessel and leave it
      s.tissue = kLabelVessel;
      k.add(5, s);
      s.tissue = 0;
      k.add(5, s);
    }
    s.tissue = kLabelBrain;
    s.force_n = 1.0;  // over brain's 0.35 N
    k.add(int(c.over_limit_s * 1000.0), s);
    const SessionMetrics m = k.acc.total();
    EXPECT_GT(m.composite, previous) << c.name << " should rank above the case before it";
    previous = m.composite;
    if (c.tumour == 0) {
      EXPECT_EQ(m.composite, 0.0) << "a session that removes nothing scores 0";
    }
  }
}

TEST(Metrics, TissueLimitsAndTheCriticalFlagAreReadFromTheTable) {
  const TissueTable t = TissueTable::parse(
      R"({"tissues": {"4": {"name": "brain", "force_limit_n": 0.4}, "9": {"name": "nerve", "critical": true}}})", "t.json");
  EXPECT_EQ(t[4].force_limit_n, 0.4);
  EXPECT_TRUE(t[9].critical);
  EXPECT_THROW(TissueTable::parse(R"({"tissues": {"4": {"force_limit_n": -1}}})", "t.json"), InputError);
  EXPECT_THROW(TissueTable::parse(R"({"tissues": {"4": {"force_limit": 0.3}}})", "t.json"), InputError);
}

}  // namespace
}  // namespace microsim

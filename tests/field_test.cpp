// The operating field (scene/fluid/): blood that pools level along gravity, conserves
// its volume, runs off at the opening and spills from basin to basin; sources opened by
// cuts at the flow their lumen gives; the aspirator, the bipolar and irrigation. Each
// figure is checked against arithmetic on the phantom's shape (a box's cross-section, a
// lumen's area times a velocity), not against the code's own output.
#include <gtest/gtest.h>

#include <cmath>

#include "scene/fluid/operating_field.h"
#include "scene/fluid/pool_flow.h"
#include "scene/llo_encode.h"
#include "scene/volume.h"

namespace microsim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A block of brain with air above z >= top: dims^3 at 1 mm.
Volume brainBlock(int n, int top) {
  Volume v;
  v.dims = {n, n, n};
  v.samples.assign(v.voxelCount(), 0);
  v.labels.assign(v.voxelCount(), 0);
  for (int z = 0; z < top; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        v.samples[v.index(x, y, z)] = 120;
        v.labels[v.index(x, y, z)] = kLabelBrain;
      }
  v.source = "brain block";
  return v;
}

Llo encode(const Volume& v) { return encodeLlo(v, LloParams{.min_edge = 8, .variance = 0.0, .threshold = -1}, nullptr, 4096, 4096); }

// Sets the box [lo, hi) of the grid to cavity.
void carveGrid(FieldGrid& g, glm::ivec3 lo, glm::ivec3 hi) {
  for (int z = lo.z; z < hi.z; ++z)
    for (int y = lo.y; y < hi.y; ++y)
      for (int x = lo.x; x < hi.x; ++x) g[g.index(x, y, z)] = FieldGrid::kCavity;
}

double layerSum(const FieldGrid& g, const std::vector<WetVoxel>& wet, int z) {
  double s = 0.0;
  for (const WetVoxel& w : wet)
    if (g.voxelOf(w.index).z == z) s += w.fill;
  return s;
}

// A pool flow over the grid (1 mm voxels, gravity along -z) and what its settling leaves.
struct Settling {
  explicit Settling(const FieldGrid& g) : flow(g.dims(), {1.0, 1.0, 1.0}, {0.0, 0.0, 1.0}) {}
  void settle(FieldGrid& g, std::vector<Pool>& pools) { flow.settle(g, pools, wet, remap, r); }
  PoolFlow flow;
  std::vector<WetVoxel> wet;
  std::vector<int> remap;
  SettleResult r;
};

double total(const std::vector<WetVoxel>& wet) {
  double s = 0.0;
  for (const WetVoxel& w : wet) s += w.fill;
  return s;
}

TEST(PoolFlow, BloodInABoxStandsLevelAtItsVolumeOverTheFloorArea) {
  const Llo start = encode(brainBlock(32, 32));
  FieldGrid g(start, TissueTable());
  carveGrid(g, {5, 6, 4}, {15, 14, 16});  // a 10 x 8 mm floor, 12 mm deep
  Settling s(g);
  // Poured at the top of the box's far corner: it falls to the floor.
  std::vector<Pool> pools{{uint32_t(g.index(14, 13, 15)), 200.0, 0.0}};
  s.settle(g, pools);
  // 200 mm^3 over 80 mm^2: 2.5 mm deep. Two whole layers and half the third...
  EXPECT_NEAR(layerSum(g, s.wet, 4), 80.0, 1e-4);
  EXPECT_NEAR(layerSum(g, s.wet, 5), 80.0, 1e-4);
  EXPECT_NEAR(layerSum(g, s.wet, 6), 40.0, 1e-4);
  // ...level: every voxel of it half full.
  for (const WetVoxel& w : s.wet)
    if (g.voxelOf(w.index).z == 6) {
      EXPECT_NEAR(w.fill, 0.5, 1e-6);
    }
  // and the fall from the pouring point down the wall: the only wet voxels above.
  double above = 0.0;
  for (int z = 7; z < 16; ++z) above += layerSum(g, s.wet, z);
  EXPECT_NEAR(above, 0.0, 1e-9);
  EXPECT_NEAR(total(s.wet), 200.0, 1e-3);
  EXPECT_EQ(s.r.runoff_blood, 0.0);
}

TEST(PoolFlow, APoolThatReachesTheOpeningRunsOffAndStandsNoHigher) {
  const Llo start = encode(brainBlock(32, 20));  // air from z = 20 up
  FieldGrid g(start, TissueTable());
  carveGrid(g, {5, 6, 10}, {15, 14, 20});  // 10 deep, open at its top
  Settling s(g);
  std::vector<Pool> pools{{uint32_t(g.index(10, 10, 12)), 1500.0, 500.0}};
  s.settle(g, pools);
  // The box holds 800 mm^3; the other 1200 of the 2000 poured ran off, blood and rinse
  // in the pool's proportion (3:1).
  EXPECT_NEAR(total(s.wet), 800.0, 1e-3);
  ASSERT_EQ(pools.size(), 1u);
  EXPECT_NEAR(pools[0].total(), 800.0, 1e-6);
  EXPECT_NEAR(s.r.runoff_blood, 900.0, 1e-6);
  EXPECT_NEAR(s.r.runoff_saline, 300.0, 1e-6);
}

TEST(PoolFlow, ABasinFillsToItsRidgeBeforeTheBloodSpillsIntoTheNext) {
  const Llo start = encode(brainBlock(32, 32));
  FieldGrid g(start, TissueTable());
  carveGrid(g, {4, 4, 2}, {9, 9, 12});     // basin A: 5 x 5, z 2..11
  carveGrid(g, {14, 4, 2}, {19, 9, 12});   // basin B, beside it
  carveGrid(g, {9, 6, 9}, {14, 7, 12});    // a channel between them, its floor at z = 9
  Settling s(g);
  // 175 mm^3 is A to its ridge (7 layers of 25): none in B.
  std::vector<Pool> pools{{uint32_t(g.index(6, 6, 11)), 175.0, 0.0}};
  s.settle(g, pools);
  for (int z = 2; z <= 8; ++z) EXPECT_NEAR(layerSum(g, s.wet, z), 25.0, 1e-4) << "A's layer " << z;
  for (const WetVoxel& w : s.wet) EXPECT_LT(g.voxelOf(w.index).x, 9) << "blood past the ridge";
  // 100 more: it runs over the ridge into B and fills B from its floor.
  pools = {{uint32_t(g.index(6, 6, 11)), 275.0, 0.0}};
  s.settle(g, pools);
  double a_below_ridge = 0.0;
  for (const WetVoxel& w : s.wet)
    if (g.voxelOf(w.index).x < 9 && g.voxelOf(w.index).z <= 8) a_below_ridge += w.fill;
  EXPECT_NEAR(a_below_ridge, 175.0, 1e-4) << "A stays full to its ridge";
  double b_floor = 0.0;
  for (const WetVoxel& w : s.wet)
    if (g.voxelOf(w.index).x >= 14 && g.voxelOf(w.index).z == 2) b_floor += w.fill;
  EXPECT_NEAR(b_floor, 25.0, 1e-4) << "B's floor is covered";
  EXPECT_NEAR(total(s.wet), 275.0, 1e-3);
}

TEST(PoolFlow, TwoPoolsThatMeetBecomeOne) {
  const Llo start = encode(brainBlock(32, 32));
  FieldGrid g(start, TissueTable());
  carveGrid(g, {4, 4, 2}, {20, 12, 10});
  Settling s(g);
  std::vector<Pool> pools{{uint32_t(g.index(5, 5, 9)), 100.0, 0.0}, {uint32_t(g.index(18, 10, 9)), 60.0, 40.0}};
  s.settle(g, pools);
  ASSERT_EQ(pools.size(), 1u);
  EXPECT_EQ(s.remap[0], 0);
  EXPECT_EQ(s.remap[1], 0);
  EXPECT_NEAR(pools[0].blood, 160.0, 1e-9);
  EXPECT_NEAR(pools[0].saline, 40.0, 1e-9);
  // 200 over the 16 x 8 floor: 1.5625 layers.
  EXPECT_NEAR(layerSum(g, s.wet, 2), 128.0, 1e-4);
  EXPECT_NEAR(layerSum(g, s.wet, 3), 72.0, 1e-4);
}

// The field on a block of brain with a vessel (1 mm lumen) running along x at z = 20.
struct VesselScene {
  Volume v = brainBlock(48, 32);
  Llo start;
  TissueTable tissues;
  FieldConfig cfg;
  // brain_oozes: false for the vessel's bleeding alone.
  explicit VesselScene(bool brain_oozes = true) {
    if (!brain_oozes) tissues[kLabelBrain].ooze_ml_per_s_per_mm3 = 0.0;
    for (int x = 0; x < 48; ++x)
      for (int y = 23; y <= 24; ++y)
        for (int z = 19; z <= 20; ++z) v.labels[v.index(x, y, z)] = kLabelVessel;
    start = encode(v);
    cfg.vessel_radius_mm = 1.0;
    cfg.tools[0] = {1.5, 0.0, 0.0};  // a probe
    cfg.tools[1] = {1.5, 3.0, 0.0};  // the aspirator: 3 mL/s
    cfg.tools[2] = {1.0, 0.0, 1.5};  // the bipolar: 1.5 s seals a source
  }
};

CutRecord removeAll(glm::dvec3 at, double r, uint64_t tick) {
  CutRecord c;
  c.kind = CutRecord::kCut;
  c.law = CutRecord::kRemoveAll;
  c.tick = tick;
  c.time_ns = int64_t(tick) * 1000000;
  for (int a = 0; a < 3; ++a) c.centre_mm[a] = float(at[a]);
  c.radius_mm = float(r);
  return c;
}

CutRecord fieldTick(uint64_t tick, uint8_t tool, glm::dvec3 tip, uint8_t flags) {
  CutRecord c;
  c.kind = CutRecord::kField;
  c.tick = tick;
  c.time_ns = int64_t(tick) * 1000000;
  c.tool = tool;
  c.law = flags;
  for (int a = 0; a < 3; ++a) c.centre_mm[a] = float(tip[a]);
  return c;
}

// A 3 mm burr down through the vessel at (24, 24), one record a tick; the next tick.
uint64_t drillThroughTheVessel(OperatingField& f) {
  uint64_t tick = 0;
  for (double z = 33.0; z >= 16.0; z -= 0.5) f.apply(removeAll({24.0, 24.0, z}, 3.0, tick++));
  return tick;
}

TEST(OperatingField, ACutVesselBleedsAtItsLumensFlowUntilTheBipolarSealsIt) {
  VesselScene s(/*brain_oozes=*/false);  // the vessel alone (brain's ooze: below)
  OperatingField f(s.start, s.tissues, s.cfg, 4096);
  OperatingField twin(s.start, s.tissues, s.cfg, 4096);
  const auto both = [&](const CutRecord& r) {
    f.apply(r);
    twin.apply(r);
  };
  uint64_t tick = 0;
  for (double z = 33.0; z >= 16.0; z -= 0.5) both(removeAll({24.0, 24.0, z}, 3.0, tick++));
  ASSERT_EQ(f.sources().size(), 1u) << "the cut through the vessel opened one source";
  const BleedingSource src = f.sources()[0];
  EXPECT_TRUE(src.vessel);
  EXPECT_EQ(src.state, BleedingSource::kOpen);
  EXPECT_NEAR(src.at_mm[2], 20.0, 1.0) << "where the vessel was cut";
  // The flow: 150 mm/s through a 1 mm lumen, 150 * pi mm^3/s.
  const double q_ml_s = 150.0 * kPi * 1.0 * 1.0 * 1e-3;
  EXPECT_NEAR(src.flow_ml_s, q_ml_s, 1e-12);
  // Half a second with the probe held above: the loss is the flow times the time, and
  // all of it stands in the shaft (it holds ~480 mm^3).
  const glm::dvec3 above(24.0, 24.0, 40.0), floor(24.0, 24.0, 14.5);
  tick = 1000;
  for (int k = 0; k < 25; ++k, tick += 20) both(fieldTick(tick, 0, above, 0));
  FieldMetrics m = f.metrics();
  EXPECT_NEAR(m.blood_loss_ml, q_ml_s * 0.5, 1e-9);
  EXPECT_NEAR(m.in_field_ml, m.blood_loss_ml, 1e-9);
  EXPECT_EQ(m.runoff_ml, 0.0);
  const double standing = m.in_field_ml;
  // Its level: the shaft's floor is the sphere cap under z = 16, then a 3 mm cylinder; it
  // is wet only low down.
  double top = 0.0;
  for (const FieldVoxel& v : f.picture()) top = std::max(top, double(f.grid().voxelOf(v.index).z));
  EXPECT_LT(top, 30.0);
  EXPECT_GT(top, 13.0);
  // The aspirator at the floor, on, for half a second: at 3 mL/s it takes the pool and the
  // inflow (0.47 mL/s) and more, so the pool is down to what one step lets in.
  for (int k = 0; k < 25; ++k, tick += 20) both(fieldTick(tick, 1, floor, kFieldSwitchOn));
  m = f.metrics();
  EXPECT_LT(m.in_field_ml, q_ml_s * 0.02 + 1e-9);
  EXPECT_LT(m.in_field_ml, standing);
  EXPECT_NEAR(m.suctioned_ml + m.in_field_ml + m.runoff_ml, m.blood_loss_ml, 1e-9) << "blood is neither made nor lost";
  // The bipolar on the source with the pedal down: 1.5 s seals it.
  const glm::dvec3 at(src.at_mm[0], src.at_mm[1], src.at_mm[2]);
  const uint64_t bipolar_from = tick;
  int steps = 0;
  while (f.sources()[0].state == BleedingSource::kOpen && steps < 200) {
    both(fieldTick(tick, 2, at, kFieldSwitchOn));
    tick += 20;
    ++steps;
  }
  ASSERT_EQ(f.sources()[0].state, BleedingSource::kCoagulated);
  EXPECT_NEAR(double(steps) * 0.02, 1.5, 0.021);
  const double control = f.sources()[0].controlled_s - f.sources()[0].opened_s;
  EXPECT_NEAR(control, double(bipolar_from) * 0.001 + 1.5 - src.opened_s, 0.021);
  size_t charred = 0;
  for (const FieldVoxel& v : f.picture()) charred += v.charred > 200;
  EXPECT_GT(charred, 3u) << "the sealed spot is charred";
  // Sealed, it bleeds no more.
  const double lost = f.metrics().blood_loss_ml;
  for (int k = 0; k < 50; ++k, tick += 20) both(fieldTick(tick, 0, above, 0));
  m = f.metrics();
  EXPECT_EQ(m.blood_loss_ml, lost);
  EXPECT_EQ(m.sources_open, 0);
  EXPECT_EQ(m.coagulated, 1);
  EXPECT_NEAR(m.mean_control_s, control, 1e-12);
  // Fed the same stream, a second field is the same bit for bit.
  EXPECT_EQ(f.checksum(), twin.checksum());
  // A reset clears the field (the loss stays counted).
  both(CutRecord{.kind = CutRecord::kReset});
  EXPECT_TRUE(f.picture().empty());
  EXPECT_TRUE(f.pools().empty());
  EXPECT_EQ(f.metrics().blood_loss_ml, lost);
}

TEST(OperatingField, HeldLiftedAndPutBackTheBipolarStartsItsTimeAgain) {
  VesselScene s(/*brain_oozes=*/false);
  OperatingField f(s.start, s.tissues, s.cfg, 4096);
  uint64_t tick = drillThroughTheVessel(f);
  ASSERT_EQ(f.sources().size(), 1u);
  const glm::dvec3 at(f.sources()[0].at_mm[0], f.sources()[0].at_mm[1], f.sources()[0].at_mm[2]);
  tick = 1000;
  for (int round = 0; round < 4; ++round) {
    for (int k = 0; k < 50; ++k, tick += 20) f.apply(fieldTick(tick, 2, at, kFieldSwitchOn));  // 1.0 s
    f.apply(fieldTick(tick, 2, at, 0));  // the pedal lifted
    tick += 20;
  }
  EXPECT_EQ(f.sources()[0].state, BleedingSource::kOpen) << "four 1 s touches never make 1.5 s";
  // Above the vessel's open end by more than its tip and reach (the end is 2 mm high,
  // the spot at its foot or its top), it does nothing.
  for (int k = 0; k < 100; ++k, tick += 20) f.apply(fieldTick(tick, 2, at + glm::dvec3(0.0, 0.0, 4.5), kFieldSwitchOn));
  EXPECT_EQ(f.sources()[0].state, BleedingSource::kOpen);
}

// The vessel cut through leaves two ends in the hole's wall, 6 mm apart; the source's
// spot is one voxel of them. The forceps on the other end, the lumen's axis where it
// enters the wall, seal it as well; on the hole's brain wall beside, they do not.
TEST(OperatingField, TheBipolarOnEitherEndOfTheCutVesselSealsIt) {
  VesselScene s(/*brain_oozes=*/false);
  OperatingField f(s.start, s.tissues, s.cfg, 4096);
  uint64_t tick = drillThroughTheVessel(f);
  ASSERT_EQ(f.sources().size(), 1u);
  const double spot_x = f.sources()[0].at_mm[0];
  // The end away from the spot: the vessel's axis (y 24, z 20 mm) where it enters the wall.
  const glm::dvec3 far_end(spot_x < 24.0 ? 27.0 : 21.0, 24.0, 20.0);
  ASSERT_GT(std::abs(far_end.x - spot_x), 4.0) << "the spot is on the other end";
  tick = 1000;
  // The brain wall a quarter turn round the hole from both ends: nothing for 3 s.
  for (int k = 0; k < 150; ++k, tick += 20) f.apply(fieldTick(tick, 2, {24.0, 21.0, 20.0}, kFieldSwitchOn));
  EXPECT_EQ(f.sources()[0].state, BleedingSource::kOpen) << "brain beside the hole is not the vessel";
  int steps = 0;
  while (f.sources()[0].state == BleedingSource::kOpen && steps < 200) {
    f.apply(fieldTick(tick, 2, far_end, kFieldSwitchOn));
    tick += 20;
    ++steps;
  }
  EXPECT_EQ(f.sources()[0].state, BleedingSource::kCoagulated);
  EXPECT_NEAR(double(steps) * 0.02, 1.5, 0.021);
  size_t charred_far = 0;
  for (const FieldVoxel& v : f.picture())
    if (v.charred > 200 && glm::length(glm::dvec3(f.grid().voxelOf(v.index)) + 0.5 - far_end) < 2.0) ++charred_far;
  EXPECT_GT(charred_far, 0u) << "charred where the forceps held it";
}

TEST(OperatingField, IrrigationDilutesTheBloodAndTheAspiratorTakesUpBoth) {
  VesselScene s(/*brain_oozes=*/false);
  OperatingField f(s.start, s.tissues, s.cfg, 4096);
  uint64_t tick = drillThroughTheVessel(f);
  const glm::dvec3 above(24.0, 24.0, 40.0), floor(24.0, 24.0, 14.5);
  tick = 1000;
  for (int k = 0; k < 10; ++k, tick += 20) f.apply(fieldTick(tick, 0, above, 0));
  ASSERT_FALSE(f.picture().empty());
  EXPECT_EQ(f.picture().front().blood, 255);
  // The rinse poured from above falls into the shaft: 1 mL/s for 0.2 s.
  for (int k = 0; k < 10; ++k, tick += 20) f.apply(fieldTick(tick, 0, above, kFieldIrrigate));
  EXPECT_NEAR(f.metrics().rinse_ml, 0.2, 1e-9);
  EXPECT_NEAR(f.fluidMl() - f.bloodMl(), 0.2, 1e-9);
  const double blood_share = f.bloodMl() / f.fluidMl();
  EXPECT_NEAR(double(f.picture().front().blood) / 255.0, blood_share, 0.01);
  EXPECT_LT(blood_share, 0.6);
  for (int k = 0; k < 10; ++k, tick += 20) f.apply(fieldTick(tick, 1, floor, kFieldSwitchOn));
  EXPECT_LT(f.fluidMl(), 0.02);
}

TEST(OperatingField, BrainOozesWhereItIsCutAndStopsByItself) {
  Volume v = brainBlock(48, 32);
  const Llo start = encode(v);
  TissueTable tissues;
  tissues[kLabelBrain].ooze_ml_per_s_per_mm3 = 1e-4;
  tissues[kLabelBrain].ooze_max_ml_per_s = 0.01;
  tissues[kLabelBrain].ooze_decay_s = 0.5;
  FieldConfig cfg;
  OperatingField f(start, tissues, cfg, 4096);
  uint64_t tick = 0;
  for (double z = 33.0; z >= 20.0; z -= 0.5) f.apply(removeAll({24.0, 24.0, z}, 3.0, tick++));
  const FieldMetrics m0 = f.metrics();
  ASSERT_GE(m0.sources_opened, 1);
  double flow = 0.0;
  for (const BleedingSource& src : f.sources()) {
    EXPECT_FALSE(src.vessel);
    EXPECT_LE(src.flow_ml_s, 0.01 + 1e-15);
    flow += src.flow_ml_s;
  }
  tick = 1000;
  for (int k = 0; k < 500; ++k, tick += 20) f.apply(fieldTick(tick, 0, {24.0, 24.0, 40.0}, 0));
  const FieldMetrics m = f.metrics();
  EXPECT_EQ(m.sources_open, 0);
  EXPECT_EQ(m.stopped, m0.sources_opened);
  // An ooze fed until 0.25 s and then dying away with 0.5 s: at most flow * (0.25 + 0.5) s.
  EXPECT_GT(m.blood_loss_ml, 0.0);
  EXPECT_LE(m.blood_loss_ml, flow * (0.25 + 0.5) + 1e-12);
}

TEST(OperatingField, BloodOverTheTumoursExposedSurfaceHidesIt) {
  VesselScene s;
  // Tumour under the shaft's floor.
  for (int z = 8; z < 16; ++z)
    for (int y = 18; y < 30; ++y)
      for (int x = 18; x < 30; ++x) s.v.labels[s.v.index(x, y, z)] = kLabelTumour;
  s.start = encode(s.v);
  s.tissues[kLabelBrain].ooze_ml_per_s_per_mm3 = 0.0;
  s.tissues[kLabelTumour].ooze_ml_per_s_per_mm3 = 0.0;
  OperatingField f(s.start, s.tissues, s.cfg, 4096);
  uint64_t tick = 0;
  for (double z = 33.0; z >= 14.0; z -= 0.5) f.apply(removeAll({24.0, 24.0, z}, 3.0, tick++));
  ASSERT_GT(f.grid().rimCount(), 0u);
  tick = 1000;
  // The first steps: too little blood to cover the tumour's floor and walls.
  f.apply(fieldTick(tick, 0, {24.0, 24.0, 40.0}, 0));
  EXPECT_EQ(f.metrics().tumour_hidden_s, 0.0);
  for (int k = 0; k < 100; ++k) f.apply(fieldTick(tick += 20, 0, {24.0, 24.0, 40.0}, 0));
  EXPECT_GT(f.metrics().tumour_hidden_s, 0.5) << "two seconds of bleeding fill the tumour's pit";
  EXPECT_LT(f.metrics().tumour_hidden_s, 2.0);
}

}  // namespace
}  // namespace microsim

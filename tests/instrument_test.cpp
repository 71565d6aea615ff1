// Contact over an instrument's shape and removal by its law, on analytic phantoms:
// every figure here is worked from the phantom's geometry or from the law's formula,
// not from the code's own output.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "scene/instruments/drill_motor.h"
#include "scene/instruments/shape_contact.h"
#include "scene/instruments/wear.h"
#include "scene/llo_encode.h"
#include "scene/volume.h"
#include "tests/test_support.h"

namespace microsim {
namespace {

// A 64^3 cube of 1 mm voxels: label (and sample) where inside(p) holds at a voxel's centre.
Llo phantom(const std::function<bool(glm::dvec3)>& inside, uint8_t label, uint8_t sample = 120) {
  return test::labelPhantom([&](glm::dvec3 p) { return inside(p) ? label : uint8_t(0); }, sample);
}

const glm::dvec3 kUp(0, 0, 1);
constexpr double kSkullK = 1.5;  // config/tissues.json, label 2

// Settles the proxy at a device held still.
ContactResult press(ShapeContact& c, glm::dvec3 device, glm::dvec3 axis = kUp) {
  ContactResult r;
  for (int i = 0; i < 100; ++i) r = c.update(device, glm::dvec3(0.0), axis);
  return r;
}

TEST(ShapeContact, OnAFlatSlabTheForceIsTheStiffnessTimesThePenetration) {
  const TissueTable tissues;
  const Llo llo = phantom([](glm::dvec3 p) { return p.z < 32.0; }, kLabelSkull);  // bone surface at z = 32
  ShapeContact c(llo, tissues, ContactParams{3.0});
  c.setShape({2.0, 0.0, 0.0});
  c.reset({32, 32, 50}, kUp);
  // The tip's centre touches one radius above the surface: z = 34.
  EXPECT_FALSE(press(c, {32, 32, 34.2}).in_contact);
  for (double depth : {0.25, 0.5, 1.0, 2.0}) {
    const ContactResult r = press(c, {32, 32, 34.0 - depth});
    ASSERT_TRUE(r.in_contact) << depth;
    EXPECT_NEAR(r.proxy_mm.z, 34.0, 0.02) << depth;
    EXPECT_NEAR(r.force_n.z, kSkullK * depth, 0.03 * kSkullK * depth + 0.01) << depth;
    EXPECT_NEAR(glm::length(glm::dvec3(r.force_n.x, r.force_n.y, 0.0)), 0.0, 1e-6);
    EXPECT_GT(glm::dot(r.normal, kUp), 0.9999);
  }
  // Lifted clear, nothing.
  const ContactResult air = press(c, {32, 32, 40});
  EXPECT_FALSE(air.in_contact);
  EXPECT_EQ(glm::length(air.force_n), 0.0);
}

// A slope of 21 degrees, voxelised: sliding across it 1 mm deep, the force keeps to the
// plane's true normal and to k x 1 mm, and changes smoothly from one step to the next.
TEST(ShapeContact, OnATiltedSlabTheForceFollowsTheTrueNormalWithoutAStaircase) {
  const TissueTable tissues;
  const glm::dvec3 n = glm::normalize(glm::dvec3(0.3, 0.2, 1.0));
  const glm::dvec3 o(32, 32, 30);
  const Llo llo = phantom([&](glm::dvec3 p) { return glm::dot(p - o, n) < 0.0; }, kLabelSkull);
  ShapeContact c(llo, tissues, ContactParams{3.0});
  const double r = 2.5, depth = 1.0;
  c.setShape({r, 0.0, 0.0});
  const glm::dvec3 t = glm::normalize(glm::cross(n, glm::dvec3(0, 1, 0)));
  const auto device = [&](double s) { return o + (r - depth) * n + s * t; };
  c.reset(device(-12) + 5.0 * n, kUp);
  press(c, device(-12));
  double worst_angle = 0.0, worst_mag = 0.0, worst_step = 0.0;
  glm::dvec3 last(0.0);
  for (double s = -12; s <= 12; s += 0.02) {  // 20 mm/s at 1 kHz
    const ContactResult res = c.update(device(s), 20.0 * t, kUp);
    ASSERT_TRUE(res.in_contact) << s;
    const glm::dvec3 f = res.force_n;
    const glm::dvec3 fn = glm::dot(f, n) * n;  // the friction's part is tangential
    worst_angle = std::max(worst_angle, std::acos(std::min(1.0, glm::dot(glm::normalize(res.normal), n))) * 180.0 / M_PI);
    worst_mag = std::max(worst_mag, std::abs(glm::length(fn) - kSkullK * depth));
    if (s > -11.9) worst_step = std::max(worst_step, glm::length(f - last));
    last = f;
  }
  std::printf("tilted slab: normal within %.2f deg, |Fn| within %.3f N of k*depth, largest step %.4f N per 0.02 mm\n",
              worst_angle, worst_mag, worst_step);
  EXPECT_LT(worst_angle, 5.0);
  // The trilinear iso-surface of the bare voxels rippled about the true plane with the
  // staircase's period (2.7 voxels at 21 degrees) by up to 0.36 mm: 0.55 N at bone's
  // stiffness, a washboard. On the smoothed contact field it is within a tenth of k x depth.
  EXPECT_LT(worst_mag, 0.1 * kSkullK * depth);
  // No staircase: a voxel step would jump by k x (a quarter voxel or more) = 0.375 N or
  // more in one tick; sliding 0.02 mm moves the force by about k x 0.02 mm.
  EXPECT_LT(worst_step, 0.05);
}

// A bone plate one voxel thick (a thin temporal squama) is still felt whole: smoothing
// shapes the surface between voxels but never drops a solid one. Pressed through at the
// speed of a fast hand, the tip is held on the plate, and so is the shaft when laid on it.
TEST(ShapeContact, AOneVoxelPlateHoldsTheTipAndTheShaft) {
  const TissueTable tissues;
  const Llo llo = phantom([](glm::dvec3 p) { return p.z >= 31.0 && p.z < 32.0; }, kLabelSkull);
  ShapeContact c(llo, tissues, ContactParams{3.0});
  c.setShape({1.0, 0.0, 0.0});
  c.reset({32, 32, 40}, kUp);
  ContactResult r;
  for (double z = 40; z >= 20; z -= 0.3) r = c.update({32, 32, z}, {0, 0, -300}, kUp);  // 300 mm/s, down through it
  r = press(c, {32, 32, 20});
  ASSERT_TRUE(r.in_contact);
  EXPECT_GT(r.proxy_mm.z, 32.0);  // above the plate
  EXPECT_GT(r.force_n.z, 1.5 * 10.0);  // pulled back up across the whole 12 mm: the spring, unclamped
  // The shaft alone (a tip too small to reach), lying across the plate from above.
  ShapeContact s(llo, tissues, ContactParams{3.0});
  s.setShape({0.3, 0.5, 20.0});
  const glm::dvec3 across = glm::normalize(glm::dvec3(1, 0, 0.05));
  s.reset({22, 32, 36}, across);
  for (double z = 36; z >= 28; z -= 0.3) r = s.update({22, 32, z}, {0, 0, -300}, across);
  r = press(s, {22, 32, 28}, across);
  ASSERT_TRUE(r.shaft_contact);
  EXPECT_GT(r.force_n.z, 1.5 * 2.0);
}

// A 6-DoF device turning the shaft into the wall of the bone window: the shaft's
// god-object stops at the wall, is never embedded, and the wall pushes back as a spring
// at the shaft's contact, k x lever x the turn it is held off (worked from the geometry:
// the shaft, 30 mm long and 1 mm in radius, first touches the wall 4 mm away at its top,
// sin(theta_c) = (4 - cos theta_c) / 30, theta_c = 5.73 degrees).
TEST(ShapeContact, TurningTheShaftIntoBoneIsResisted) {
  const TissueTable tissues;
  const Llo llo = phantom([](glm::dvec3 p) { return p.x >= 40.0; }, kLabelSkull);
  ShapeContact c(llo, tissues, ContactParams{3.0});
  c.setShape({2.0, 1.0, 30.0});
  const glm::dvec3 tip(36, 32, 10);
  c.reset(tip, kUp);
  const auto axis = [](double deg) { return glm::dvec3(std::sin(deg * M_PI / 180.0), 0.0, std::cos(deg * M_PI / 180.0)); };
  const double theta_c = 5.73 * M_PI / 180.0;
  ContactResult r;
  for (int i = 0; i <= 200; ++i) r = c.update(tip, glm::dvec3(0.0), axis(0.05 * i));
  ASSERT_FALSE(r.embedded);
  ASSERT_TRUE(r.shaft_contact);
  EXPECT_FALSE(r.tip_contact);
  const double held = std::acos(std::clamp(r.proxy_axis.z, -1.0, 1.0));
  EXPECT_NEAR(held, theta_c, 0.4 * M_PI / 180.0);
  const double expected = kSkullK * 30.0 * (10.0 * M_PI / 180.0 - theta_c);  // 3.35 N
  std::printf("shaft turned 10 deg into bone: held at %.2f deg, force %.3f N against k L dtheta = %.3f N\n",
              held * 180.0 / M_PI, -r.force_n.x, expected);
  EXPECT_LT(r.force_n.x, 0.0);  // out of the wall
  // Within a fifth: the lever is the touching points' mean height, a little under the top.
  EXPECT_NEAR(-r.force_n.x, expected, 0.2 * expected);
  // Turned back clear: free again, nothing held.
  for (int i = 200; i >= 0; --i) r = c.update(tip, glm::dvec3(0.0), axis(0.05 * i));
  EXPECT_FALSE(r.in_contact);
  EXPECT_EQ(glm::length(r.force_n), 0.0);
  EXPECT_NEAR(r.proxy_axis.z, 1.0, 1e-9);
}

// Brain 12 mm deep over bone (config/tissues.json: brain 0.12 N/mm, yielding at 1.0 N):
// a blunt probe pressed into it is held at k x depth until the pull reaches the yield,
// then the brain gives way and the probe passes through it with no force, until the bone
// under it stops it at bone's stiffness. Drawn out and pressed again, the brain holds
// once more.
TEST(ShapeContact, SoftTissuePressedPastItsYieldGivesWayButBoneStillStops) {
  const TissueTable tissues;
  const double k_brain = tissues[kLabelBrain].stiffness_n_per_mm, yield = tissues[kLabelBrain].yield_n;
  ASSERT_GT(yield, 0.0);
  const Llo llo = test::labelPhantom(
      [](glm::dvec3 p) { return p.z < 20.0 ? uint8_t(kLabelSkull) : p.z < 32.0 ? uint8_t(kLabelBrain) : uint8_t(0); }, 100);
  ShapeContact c(llo, tissues, ContactParams{3.0});
  c.setShape({1.0, 0.0, 0.0});
  c.reset({32, 32, 40}, kUp);
  press(c, {32, 32, 40});
  // The tip (1 mm) touches the brain at z = 33: pressed 0.1 mm a tick (100 mm/s).
  double z = 33.0, last_held = 0.0;
  ContactResult r;
  bool gave = false;
  for (; z > 22.0 && !gave; z -= 0.01) {
    r = c.update({32, 32, z}, glm::dvec3(0.0), kUp);
    gave = r.gave_way;
    if (!gave && r.in_contact) {
      EXPECT_NEAR(r.force_n.z, k_brain * (33.0 - z), 0.02) << z;
      last_held = r.force_n.z;
    }
  }
  ASSERT_TRUE(gave);
  EXPECT_NEAR(last_held, yield, 0.02);  // held up to the yield
  EXPECT_NEAR(33.0 - z, yield / k_brain, 0.2);
  // Through the brain, no force, but still touching it (the aspirator's mouth is in it).
  r = press(c, {32, 32, 26});
  EXPECT_TRUE(r.pierced);
  EXPECT_TRUE(r.tip_contact);
  EXPECT_EQ(r.label, kLabelBrain);
  EXPECT_EQ(glm::length(r.force_n), 0.0);
  // The bone under it (its surface at z = 20, the tip's centre held at 21): 1.5 N/mm.
  r = press(c, {32, 32, 20.5});
  ASSERT_TRUE(r.in_contact);
  EXPECT_NEAR(r.proxy_mm.z, 21.0, 0.05);
  EXPECT_NEAR(r.force_n.z, kSkullK * 0.5, 0.05);
  // Drawn out of the brain and pressed again: it holds again.
  press(c, {32, 32, 40});
  r = press(c, {32, 32, 32.0});
  EXPECT_FALSE(r.pierced);
  EXPECT_NEAR(r.force_n.z, k_brain * 1.0, 0.02);
}

// The tip pressed 1 mm into brain while the shaft is pressed 0.5 mm into the bone wall
// beside it: each part is a spring of its own tissue along its own normal, so the brain
// pushes back with k_brain x 1 mm = 0.12 N and the wall with k_bone x 0.5 mm = 0.75 N (one
// blended stiffness for the whole shape gave the brain the bone's stiffness, and the tip
// held in soft tissue was pushed out at the device's clamp).
TEST(ShapeContact, TipAndShaftEachPushWithTheirOwnTissue) {
  const TissueTable tissues;
  const Llo llo = test::labelPhantom(
      [](glm::dvec3 p) { return p.x >= 40.0 && p.z >= 30.0 ? uint8_t(kLabelSkull) : p.z < 20.0 ? uint8_t(kLabelBrain) : uint8_t(0); },
      100);
  ShapeContact c(llo, tissues, ContactParams{3.0});
  c.setShape({2.0, 1.0, 30.0});
  c.reset({30, 32, 26}, kUp);
  const ContactResult r = press(c, {39.5, 32, 21});
  ASSERT_TRUE(r.tip_contact);
  ASSERT_TRUE(r.shaft_contact);
  EXPECT_NEAR(r.proxy_mm.x, 39.0, 0.05);
  EXPECT_NEAR(r.proxy_mm.z, 22.0, 0.05);
  EXPECT_NEAR(r.force_n.z, tissues[kLabelBrain].stiffness_n_per_mm * 1.0, 0.02);
  EXPECT_NEAR(r.force_n.x, -kSkullK * 0.5, 0.05);
  EXPECT_NEAR(r.normal_force_n, tissues[kLabelBrain].stiffness_n_per_mm * 1.0, 0.02);  // the tip's own
}

// Sliding from skin (0.25 N/mm) onto bone (1.5 N/mm) at 1 mm: the stiffness blends over
// the tissues the shell touches, so the force rises over the crossing, not in one tick.
TEST(ShapeContact, CrossingFromSkinToBoneStiffensSmoothly) {
  const TissueTable tissues;
  const Llo llo = test::labelPhantom(
      [](glm::dvec3 p) { return p.z >= 32.0 ? uint8_t(0) : p.x < 32.0 ? uint8_t(kLabelSkin) : uint8_t(kLabelSkull); }, 100);
  ShapeContact c(llo, tissues, ContactParams{3.0});
  c.setShape({2.0, 0.0, 0.0});
  c.reset({20, 32, 40}, kUp);
  press(c, {20, 32, 33});
  double largest = 0.0, first = 0.0, last = 0.0;
  for (double x = 20; x <= 44; x += 0.02) {  // 20 mm/s
    const ContactResult r = c.update({x, 32, 33}, {20, 0, 0}, kUp);
    const double fz = r.force_n.z;
    if (x > 20) largest = std::max(largest, std::abs(fz - last));
    if (x == 20) first = fz;
    last = fz;
  }
  std::printf("skin to bone: %.3f N to %.3f N, largest step %.4f N per 0.02 mm\n", first, last, largest);
  EXPECT_NEAR(first, 0.25, 0.03);
  EXPECT_NEAR(last, 1.5, 0.1);
  // In one step it would jump by 1.25 N; the blend spreads it over the tip's width.
  EXPECT_LT(largest, 0.03);
}

TEST(ShapeContact, OnASphereTheNormalIsRadialAndTheForceFollowsTheDepth) {
  const TissueTable tissues;
  const glm::dvec3 centre(32, 32, 32);
  const double big = 14.0, r = 2.0;
  const Llo llo = phantom([&](glm::dvec3 p) { return glm::length(p - centre) < big; }, kLabelSkull);
  ShapeContact c(llo, tissues, ContactParams{3.0});
  c.setShape({r, 0.0, 0.0});
  for (const glm::dvec3 dir : {glm::dvec3(0, 0, 1), glm::normalize(glm::dvec3(1, 1, 1)), glm::normalize(glm::dvec3(-1, 0.4, 0.7)),
                               glm::normalize(glm::dvec3(0.2, -1, 0.1))}) {
    c.reset(centre + (big + r + 6.0) * dir, kUp);
    const ContactResult res = press(c, centre + (big + r - 0.8) * dir);
    ASSERT_TRUE(res.in_contact);
    // The 1 mm voxelisation of a 14 mm sphere tilts its surface locally by a few degrees.
    EXPECT_GT(glm::dot(res.normal, dir), std::cos(8.0 * M_PI / 180.0));
    // The proxy rests a tip's radius off the sphere (the voxelised surface lies within
    // a quarter voxel of the true one), and pushes back along the radius.
    EXPECT_NEAR(glm::length(res.proxy_mm - centre), big + r, 0.3);
    EXPECT_NEAR(glm::dot(res.force_n, dir), kSkullK * (glm::length(res.proxy_mm - centre) - (big + r - 0.8)), 0.02);
  }
}

// Bone overhead at x >= 40 (z >= 30); the tip stays below it, in free space, while the
// shaft runs up through the bone's height: pressing it sideways into that wall is felt.
TEST(ShapeContact, TheShaftCannotPassThroughBoneAndPushesBackSideways) {
  const TissueTable tissues;
  const Llo llo = phantom([](glm::dvec3 p) { return p.x >= 40.0 && p.z >= 30.0; }, kLabelSkull);
  ShapeContact c(llo, tissues, ContactParams{3.0});
  const double rs = 1.0;
  c.setShape({2.0, rs, 30.0});
  c.reset({30, 32, 20}, kUp);
  const ContactResult res = press(c, {41, 32, 20});
  ASSERT_TRUE(res.in_contact);
  EXPECT_TRUE(res.shaft_contact);
  EXPECT_FALSE(res.tip_contact);
  // The shaft's side rests on the wall: its axis one shaft radius short of x = 40.
  EXPECT_NEAR(res.proxy_mm.x, 40.0 - rs, 0.15);
  EXPECT_NEAR(res.force_n.x, -kSkullK * (41.0 - res.proxy_mm.x), 0.02);
  EXPECT_LT(res.normal.x, -0.99);
  // The same motion with a tip only passes under the wall freely.
  c.setShape({2.0, 0.0, 0.0});
  c.reset({30, 32, 20}, kUp);
  EXPECT_FALSE(press(c, {41, 32, 20}).in_contact);
  // Brain yields to the shaft (only rigid tissue stops it).
  const Llo soft = phantom([](glm::dvec3 p) { return p.x >= 40.0 && p.z >= 30.0; }, kLabelBrain);
  ShapeContact s(soft, tissues, ContactParams{3.0});
  s.setShape({2.0, rs, 30.0});
  s.reset({30, 32, 20}, kUp);
  EXPECT_FALSE(press(s, {41, 32, 20}).in_contact);
}

// A tip in a pocket under an overhang of bone, with the pocket's way out up and to the
// right, and the hand pulled up and to the right past the overhang: the tool slides
// along the ceiling and out of the pocket, never held at the spot where the pull began.
TEST(ShapeContact, ATipUnderAnOverhangSlidesOutTowardsTheHand) {
  const TissueTable tissues;
  const auto pocket = [](glm::dvec3 p) {
    const bool cave = p.x > 20 && p.x < 44 && p.y > 20 && p.y < 44 && p.z > 20 && p.z < 30;
    const bool way_out = p.x > 36 && p.x < 44 && p.y > 20 && p.y < 44 && p.z >= 30;
    return !cave && !way_out;
  };
  const Llo llo = phantom(pocket, kLabelSkull);
  ShapeContact c(llo, tissues, ContactParams{3.0});
  c.setShape({2.0, 0.0, 0.0});
  c.reset({26, 32, 24}, kUp);
  ASSERT_TRUE(c.clear({26, 32, 24}));
  ContactResult r;
  for (int i = 0; i < 3000; ++i) r = c.update({40 + 0.01 * i, 32, 40 + 0.01 * i}, glm::dvec3(0.0), kUp);
  EXPECT_GT(r.proxy_mm.z, 32.0) << "still in the pocket at " << r.proxy_mm.x << ", " << r.proxy_mm.z;
}

// A start or a reset inside tissue: zero force wherever the device goes inside, and
// once it is out the surface is felt again from outside.
TEST(ShapeContact, AStartInsideTissueNeverTrapsTheTool) {
  const TissueTable tissues;
  const Llo llo = phantom([](glm::dvec3 p) { return p.z < 32.0; }, kLabelSkull);
  ShapeContact c(llo, tissues, ContactParams{3.0});
  c.setShape({2.0, 0.0, 0.0});
  c.reset({32, 32, 25}, kUp);  // 9 mm into bone
  for (const glm::dvec3 d : {glm::dvec3(32, 32, 25), glm::dvec3(33, 32, 25), glm::dvec3(32, 31, 24), glm::dvec3(32, 32, 30)}) {
    const ContactResult r = c.update(d, glm::dvec3(0.0), kUp);
    EXPECT_TRUE(r.embedded);
    EXPECT_EQ(glm::length(r.force_n), 0.0);
    EXPECT_EQ(r.proxy_mm, d);  // the tool goes where the hand does
  }
  EXPECT_FALSE(c.update({32, 32, 36}, glm::dvec3(0.0), kUp).embedded);  // out
  const ContactResult back = press(c, {32, 32, 33});
  EXPECT_TRUE(back.in_contact);
  EXPECT_NEAR(back.force_n.z, kSkullK * 1.0, 0.05);
  // Started inside brain (over bone): as if it had pierced it, no force and its tip in
  // the brain (an aspirator takes what it is in), but the bone under it still stops it;
  // drawn out, the brain's surface is felt again.
  const Llo soft = test::labelPhantom(
      [](glm::dvec3 p) { return p.z < 20.0 ? uint8_t(kLabelSkull) : p.z < 32.0 ? uint8_t(kLabelBrain) : uint8_t(0); }, 100);
  ShapeContact s(soft, tissues, ContactParams{3.0});
  s.setShape({2.0, 0.0, 0.0});
  s.reset({32, 32, 26}, kUp);
  ContactResult r = s.update({32, 32, 26}, glm::dvec3(0.0), kUp);
  EXPECT_FALSE(r.embedded);
  EXPECT_TRUE(r.pierced);
  EXPECT_TRUE(r.tip_contact);
  EXPECT_EQ(glm::length(r.force_n), 0.0);
  r = press(s, {32, 32, 21}, kUp);  // 1 mm into the bone under it
  EXPECT_NEAR(r.force_n.z, kSkullK * 1.0, 0.05);
  press(s, {32, 32, 40});
  r = press(s, {32, 32, 33});
  EXPECT_FALSE(r.pierced);
  EXPECT_NEAR(r.force_n.z, tissues[kLabelBrain].stiffness_n_per_mm * 1.0, 0.02);
}

// Withdrawing at 500 mm/s from brain: damping (0.001 N s/mm) would exceed the spring
// (0.12 N/mm x 1 mm); the force never points into the tissue.
TEST(ShapeContact, WithdrawingFastNeverPullsTheToolIn) {
  const TissueTable tissues;
  const Llo llo = phantom([](glm::dvec3 p) { return p.z < 32.0; }, kLabelBrain);
  ShapeContact c(llo, tissues, ContactParams{3.0});
  c.setShape({2.0, 0.0, 0.0});
  c.reset({32, 32, 40}, kUp);
  press(c, {32, 32, 33});
  for (double z = 33.0; z < 34.0; z += 0.5) {
    const ContactResult r = c.update({32, 32, z}, {0, 0, 500}, kUp);
    EXPECT_GE(r.force_n.z, 0.0);
    EXPECT_GE(r.normal_force_n, 0.0);
  }
  // Pressing in, damping adds to the spring.
  const ContactResult in = c.update({32, 32, 33}, {0, 0, -100}, kUp);
  EXPECT_NEAR(in.force_n.z, 0.12 * 1.0 + 0.001 * 100, 0.01);
}

// Archard's law on one tissue, record by record: the material removed is K F v dt / H
// for each record, linear in the record's amount (force) and inverse in the hardness,
// and amounts far under one intensity unit accumulate.
TEST(Wear, AbrasiveRemovalIsTheLawsVolumeLinearInForceAndInverseInHardness) {
  for (double hardness : {300.0, 600.0}) {
    TissueTable tissues;
    tissues[kLabelSkull].hardness_n_per_mm2 = hardness;
    for (double force : {0.5, 1.0, 2.0}) {
      Llo llo = phantom([](glm::dvec3 p) { return p.z < 32.0; }, kLabelSkull);
      MaterialField field(llo, 256);
      RemovalCounts counts;
      const double k = 0.8, v = 2.0 * M_PI * 60000.0 / 60.0 * 2.0, dt = 0.001;  // a 4 mm cutting burr at 60 k rpm
      CutRecord r;
      r.centre_mm[0] = 32;
      r.centre_mm[1] = 32;
      r.centre_mm[2] = 34;
      r.radius_mm = 3.0;
      r.law = CutRecord::kAbrasive;
      r.amount = float(k * force * v * dt);  // 1 mm^3 voxels
      for (int i = 0; i < 40; ++i) ASSERT_EQ(wearSphere(llo, field, tissues, r, counts), EditStatus::kOk);
      // While no voxel at the contact has run out, the law holds exactly.
      ASSERT_EQ(counts.removed[kLabelSkull], 0u);
      const double expect_mm3 = double(r.amount) / hardness * 40;
      EXPECT_NEAR(counts.material[kLabelSkull], expect_mm3, 1e-4 * expect_mm3) << force << " N on H " << hardness;
      EXPECT_NEAR(counts.by_tool[0], expect_mm3, 1e-4 * expect_mm3);
      // 40 ms at 0.5 N on bone is ~0.3 mm^3, spread over the voxels at the contact:
      // a small fraction of each, counted all the same.
    }
  }
}

// The time to remove a voxel depends on its tissue, never on how bright the scan is.
// The aspirator at the surface of a slab under z = 32: suction 0.8 for 1 ms.
CutRecord suction() {
  CutRecord r;
  r.centre_mm[0] = r.centre_mm[1] = 32;
  r.centre_mm[2] = 34;
  r.radius_mm = 3.0;
  r.law = CutRecord::kAspirate;
  r.amount = 0.8f * 0.001f;
  return r;
}

TEST(Wear, RemovalIgnoresTheScansBrightness) {
  const TissueTable tissues;
  double removed[2];
  int i = 0;
  for (uint8_t brightness : {uint8_t(40), uint8_t(220)}) {
    Llo llo = phantom([](glm::dvec3 p) { return p.z < 32.0; }, kLabelTumour, brightness);
    MaterialField field(llo, 256);
    RemovalCounts counts;
    const CutRecord r = suction();
    for (int k = 0; k < 500; ++k) ASSERT_EQ(wearSphere(llo, field, tissues, r, counts), EditStatus::kOk);
    removed[i++] = counts.material[kLabelTumour];
    // Each voxel at the mouth lost 0.8 x 18/s x 0.5 s = 7.2 of itself: all of it.
    EXPECT_GT(counts.removed[kLabelTumour], 0u);
  }
  EXPECT_DOUBLE_EQ(removed[0], removed[1]);
}

TEST(Wear, TheAspiratorLeavesBoneAloneAndTakesTumourFasterThanBrain) {
  const TissueTable tissues;
  std::array<double, 3> removed{};
  int i = 0;
  for (uint8_t label : {uint8_t(kLabelSkull), uint8_t(kLabelBrain), uint8_t(kLabelTumour)}) {
    Llo llo = phantom([](glm::dvec3 p) { return p.z < 32.0; }, label);
    const Llo before = llo;
    MaterialField field(llo, 256);
    RemovalCounts counts;
    const CutRecord r = suction();
    for (int k = 0; k < 30; ++k) ASSERT_EQ(wearSphere(llo, field, tissues, r, counts), EditStatus::kOk);
    removed[size_t(i++)] = counts.material[label];
    if (label == kLabelSkull) {
      EXPECT_EQ(llo.decode().samples, before.decode().samples);
    }
  }
  EXPECT_EQ(removed[0], 0.0);
  // Per voxel: suction x aspiration_per_s x time (0.8 x {6, 18} /s x 0.03 s: 0.144 and 0.432 of each), the same voxels.
  EXPECT_NEAR(removed[2] / removed[1], 3.0, 1e-3);
}

}  // namespace
}  // namespace microsim

namespace microsim {
namespace {

// The drill's motor against its first-order lags and its folding rule, worked by hand.
TEST(DrillMotor, SpinsUpAndDownWithItsTimeConstantsStallsAndFoldsItsVibrationByOctaves) {
  const InstrumentSpec drill = InstrumentTable().find("drill")->spec;  // 60 k rpm, 0.15 s up, 0.4 s down, 5 N
  DrillMotor m;
  for (int i = 0; i < 150; ++i) m.step(drill, true, 0.0, 0.001);
  EXPECT_NEAR(m.speed(), 1.0 - std::exp(-1.0), 1e-9);  // one time constant: 63 %
  for (int i = 0; i < 2000; ++i) m.step(drill, true, 0.0, 0.001);
  EXPECT_NEAR(m.rpm(drill), 60000.0, 0.1);  // 14 time constants: within 1e-6
  // 1000 Hz folded by octaves into 80..320 Hz: 250 Hz.
  EXPECT_NEAR(m.vibrationHz(drill), 250.0, 1e-3);
  EXPECT_NEAR(m.surfaceSpeedMmS(drill), 2.0 * M_PI * 1000.0 * drill.tip_radius_mm, 0.02);
  for (int i = 0; i < 400; ++i) m.step(drill, false, 0.0, 0.001);
  EXPECT_NEAR(m.speed(), std::exp(-1.0), 1e-6);  // spin-down: one time constant, 37 % left
  // Pressed past its stall force it stops at once, and starts again under 80 % of it.
  for (int i = 0; i < 2000; ++i) m.step(drill, true, 1.0, 0.001);
  m.step(drill, true, 5.5, 0.001);
  EXPECT_TRUE(m.stalled());
  EXPECT_EQ(m.speed(), 0.0);
  EXPECT_EQ(m.vibrationN(drill, 0.4), 0.0);
  m.step(drill, true, 4.5, 0.001);
  EXPECT_TRUE(m.stalled());  // hysteresis
  m.step(drill, true, 3.9, 0.001);
  EXPECT_FALSE(m.stalled());
  EXPECT_GT(m.speed(), 0.0);
}

}  // namespace
}  // namespace microsim
namespace microsim {
namespace {

// An aspirator (a 3 mm tube with a tip as wide) through a 5.2 mm hole in a 1.6 mm plate
// of bone, on a tilted axis (the craniotomy's microscope axis), the hand pulling it along
// the axis and pressing it sideways into the hole's edge. A cylinder drawn along its own
// axis sweeps only itself: the edge pushes it sideways, and holds it back along the axis
// by Coulomb friction alone, mu times that push (bone's mu 0.2, tissues.json). With the
// shaft's points carried with the tool over the edge's voxel steps, the tube caught: 0.9
// N along the axis at a 0.5 N side push, and in the craniotomy, the 4 N clamp for 1.7 s.
TEST(ShapeContact, ATubeDrawnAlongItsAxisThroughABoneHoleIsHeldOnlyByFriction) {
  const TissueTable tissues;
  const glm::dvec3 a = glm::normalize(glm::dvec3(0.243, 0.310, 0.919));
  const glm::dvec3 centre(32, 32, 30);
  const double hole = 2.6, rs = 1.5;
  const Llo llo = test::labelPhantom([&](glm::dvec3 p) {
    const glm::dvec3 d = p - centre;
    const double lat = glm::length(d - glm::dot(d, a) * a);
    return std::abs(p.z - centre.z) < 0.8 && lat > hole ? uint8_t(kLabelSkull) : uint8_t(0);
  }, 120);
  ShapeContact c(llo, tissues, ContactParams{3.0});
  c.setShape({rs, rs, 90.0});
  const glm::dvec3 u = glm::normalize(glm::cross(a, glm::dvec3(1, 0, 0)));
  const double mu = tissues[kLabelSkull].friction;
  int pressed = 0;
  for (double side = 0.0; side <= 2.5; side += 0.3) {  // how far the hand is off the hole's axis [mm]
    const glm::dvec3 start = centre - 8.0 * a;
    c.reset(start, a);
    ASSERT_TRUE(c.clear(start));
    double worst_excess = 0.0, worst_side = 0.0;
    ContactResult r;
    for (int i = 0; i < 16000; ++i) {  // 16 mm up the axis at 1 mm/s
      r = c.update(start + (i * 0.001) * a + side * u, a, a);
      const double along = -glm::dot(r.force_n, a);
      const double across = glm::length(r.force_n + along * a);
      worst_side = std::max(worst_side, across);
      worst_excess = std::max(worst_excess, along - mu * across);
    }
    // Out through the hole, 8 mm past the plate, wherever the hand pressed it.
    EXPECT_NEAR(glm::dot(r.proxy_mm - centre, a), 8.0, 0.05) << "held at " << side << " mm off the axis";
    if (worst_side <= 0.5) {
      EXPECT_LE(worst_excess, 0.03) << side << " mm off: more held along the axis than friction holds";
      if (worst_side > 0.2) ++pressed;
    } else {
      // Pressed harder, the tip's sphere meets the edge's lower corner with its upper
      // half (inside the tube, on a real one): held back at most by the side push.
      EXPECT_LE(worst_excess, worst_side) << side << " mm off";
    }
    std::printf("%.1f mm off: side force up to %.2f N, along the axis past friction %.3f N\n", side, worst_side, worst_excess);
  }
  EXPECT_GE(pressed, 1);  // the edge was pressed, not only passed
}

}  // namespace
}  // namespace microsim

// The Novint Falcon backend without the device: its frame codec, its linkage model,
// its config, and the whole backend (firmware upload, homing, position, force,
// faults, reconnection) against the shipped USB-level emulator
// (devices/falcon_emulator.h).
#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <random>
#include <thread>

#include "devices/falcon_emulator.h"
#include "devices/falcon_probe.h"
#include "devices/falcon_setup.h"
#include "scene/error.h"
#include "test_support.h"

namespace microsim {
namespace {

using namespace std::chrono_literals;

TEST(FalconFrames, CommandRoundTripsAndRejectsBadNibbles) {
  falcon::Command c;
  c.motor[0] = -1234;
  c.motor[1] = 32767;
  c.motor[2] = -32768;
  c.leds = falcon::kLedGreen;
  c.homing = true;
  std::array<uint8_t, falcon::kFrameBytes> f{};
  falcon::encodeCommand(c, f);
  EXPECT_EQ(f[0], '<');
  EXPECT_EQ(f[15], '>');
  falcon::Command d;
  ASSERT_TRUE(falcon::decodeCommand(f, d));
  for (int i = 0; i < 3; ++i) EXPECT_EQ(d.motor[i], c.motor[i]);
  EXPECT_EQ(d.leds, falcon::kLedGreen);
  EXPECT_TRUE(d.homing);
  f[7] = 0x20;
  EXPECT_FALSE(falcon::decodeCommand(f, d));
}

TEST(FalconFrames, StreamReassemblesFramesAcrossTransfersAndDropsGarbage) {
  falcon::Report r;
  r.encoder[0] = 100;
  r.encoder[1] = -200;
  r.encoder[2] = 3000;
  r.homed = 7;
  r.buttons = 0x5;
  std::array<uint8_t, falcon::kFrameBytes> f{};
  falcon::encodeReport(r, f);
  // Transfer 1: modem bytes, junk, then the first 10 bytes of a frame.
  std::vector<uint8_t> t1 = {0x31, 0x60, 'x', 0x00};
  t1.insert(t1.end(), f.begin(), f.begin() + 10);
  // Transfer 2: modem bytes, the rest; then a frame with a bad nibble; then a good one.
  std::vector<uint8_t> t2 = {0x31, 0x60};
  t2.insert(t2.end(), f.begin() + 10, f.end());
  std::array<uint8_t, falcon::kFrameBytes> bad = f;
  bad[3] = 0x10;
  t2.insert(t2.end(), bad.begin(), bad.end());
  t2.insert(t2.end(), f.begin(), f.end());
  falcon::ReportStream s;
  std::vector<falcon::Report> got;
  const auto sink = [&](const falcon::Report& x) { got.push_back(x); };
  EXPECT_EQ(s.feed(t1, sink), 0);
  EXPECT_EQ(s.feed(t2, sink), 2);
  ASSERT_EQ(got.size(), 2u);
  for (const falcon::Report& x : got) {
    EXPECT_EQ(x.encoder[0], 100);
    EXPECT_EQ(x.encoder[1], -200);
    EXPECT_EQ(x.encoder[2], 3000);
    EXPECT_EQ(x.homed, 7);
    EXPECT_EQ(x.buttons, 5);
  }
  EXPECT_EQ(s.counters().malformed, 1u);
  // A transfer of 64-byte packets has modem bytes at every 64: they are not data.
  std::vector<uint8_t> big(2 * falcon::kFtdiPacketBytes, 'A');
  big[0] = big[1] = big[64] = big[65] = 0x31;
  EXPECT_EQ(s.feed(big, sink), 0);
}

TEST(FalconKinematics, ForwardInvertsInverseOverTheWorkspace) {
  const falcon::Geometry g;
  int solved = 0;
  for (double x = -40; x <= 40; x += 10)
    for (double y = -40; y <= 40; y += 10)
      for (double z = 80; z <= 150; z += 10) {
        glm::dvec3 theta, p;
        if (!falcon::inverse(g, {x, y, z}, theta)) continue;
        ++solved;
        ASSERT_TRUE(falcon::forward(g, theta, p)) << x << "," << y << "," << z;
        EXPECT_NEAR(glm::length(p - glm::dvec3(x, y, z)), 0.0, 1e-6) << x << "," << y << "," << z;
      }
  EXPECT_GT(solved, 400);  // most of the 9 x 9 x 8 grid is within reach
  glm::dvec3 theta;
  EXPECT_FALSE(falcon::inverse(g, {0, 0, 400}, theta));  // out of reach
}

// The Falcon's figures as libnifalcon publishes them (include/falcon/core/FalconGeometry.h,
// from R. E. Stamper's thesis): an encoder wheel of 320 slots read in quadrature, a
// 14.25 mm motor shaft on a 110 mm arm drum, 35 degrees at encoder 0; upper arm
// a = 60 mm, lower arm b = 102.5 mm, leg base r = 37.23 mm out. Written out here, not
// taken from falcon::Geometry, so that the code's constants are checked too.
constexpr double kPi = 3.14159265358979323846;
constexpr double kA = 60.0, kB = 102.5, kR = 37.233758;
double publishedAngle(int16_t counts) {
  return (35.0 + double(counts) / (320.0 * 4.0) * (14.25 / 110.0) * 360.0) * kPi / 180.0;
}
// Leg i's elbow [mm], shifted in by the grip joint's radius (the parallelogram keeps the
// grip level, so its centre is b from this point), legs 120 degrees apart from +y.
glm::dvec3 publishedElbow(int i, double theta) {
  const double leg = (90.0 - 120.0 * i) * kPi / 180.0;
  const glm::dvec3 u(std::cos(leg), std::sin(leg), 0.0);
  return (kR + kA * std::cos(theta)) * u + glm::dvec3(0.0, 0.0, kA * std::sin(theta));
}

// The Jacobian dp/dtheta by central differences of the forward kinematics alone.
glm::dmat3 jacobianByDifferences(const falcon::Geometry& g, const glm::dvec3& theta) {
  glm::dmat3 j;
  for (int k = 0; k < 3; ++k) {
    glm::dvec3 hi = theta, lo = theta, p_hi, p_lo;
    hi[k] += 1e-6;
    lo[k] -= 1e-6;
    EXPECT_TRUE(falcon::forward(g, hi, p_hi) && falcon::forward(g, lo, p_lo));
    j[k] = (p_hi - p_lo) / 2e-6;  // column k
  }
  return j;
}

TEST(FalconKinematics, EncodersReadAsLibnifalconsFiguresSay) {
  const falcon::Geometry g;
  for (int16_t c : {int16_t(-2000), int16_t(-412), int16_t(0), int16_t(1000), int16_t(3000)}) {
    const int16_t enc[3] = {c, int16_t(c / 2), int16_t(-c)};
    const glm::dvec3 t = falcon::anglesFromEncoders(g, enc);
    EXPECT_NEAR(t[0], publishedAngle(c), 1e-9);
    EXPECT_NEAR(t[1], publishedAngle(int16_t(c / 2)), 1e-9);
    EXPECT_NEAR(t[2], publishedAngle(int16_t(-c)), 1e-9);
  }
  // 1000 counts turn the arm 36.43 degrees: 1000 / 1280 of the shaft's turn, geared down 110 : 14.25.
  const int16_t k[3] = {1000, 0, 0};
  EXPECT_NEAR((falcon::anglesFromEncoders(g, k)[0] * 180.0 / kPi) - 35.0, 36.4347, 1e-3);
}

TEST(FalconKinematics, TheGripIsWhereTheArmsOfThePublishedLengthsMeet) {
  const falcon::Geometry g;
  // All arms at one angle: by symmetry the grip is on the axis, at the closed form of a
  // delta's symmetric pose, z = a sin(t) + sqrt(b^2 - (r + a cos(t))^2).
  for (double deg : {0.0, 15.0, 30.0, 45.0}) {
    const double t = deg * kPi / 180.0;
    glm::dvec3 p;
    ASSERT_TRUE(falcon::forward(g, glm::dvec3(t), p)) << deg;
    const double z = kA * std::sin(t) + std::sqrt(kB * kB - (kR + kA * std::cos(t)) * (kR + kA * std::cos(t)));
    EXPECT_NEAR(p.x, 0.0, 1e-9) << deg;
    EXPECT_NEAR(p.y, 0.0, 1e-9) << deg;
    EXPECT_NEAR(p.z, z, 1e-9) << deg;
  }
  // Any pose: the grip is one lower arm's length from each elbow.
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> counts(-1500, 1500);
  int poses = 0;
  for (int n = 0; n < 200; ++n) {
    const int16_t enc[3] = {int16_t(counts(rng)), int16_t(counts(rng)), int16_t(counts(rng))};
    glm::dvec3 p;
    if (!falcon::forward(g, falcon::anglesFromEncoders(g, enc), p)) continue;
    ++poses;
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(glm::length(p - publishedElbow(i, publishedAngle(enc[i]))), kB, 1e-6);
  }
  EXPECT_GT(poses, 150);
}

TEST(FalconKinematics, TorquesAreTheTransposedJacobianOfTheForwardKinematics) {
  // tau = J^T F with J = dp/dtheta from finite differences of forward() (which never
  // calls inverse()), at poses spread over the workspace.
  const falcon::Geometry g;
  const glm::dvec3 f(1.5, -2.0, 3.0);
  for (const glm::dvec3 t : {glm::dvec3(0.3, 0.4, 0.5), glm::dvec3(0.1, 0.6, 0.35), glm::dvec3(0.7, 0.2, 0.4)}) {
    glm::dvec3 p, tau;
    ASSERT_TRUE(falcon::forward(g, t, p));
    ASSERT_TRUE(falcon::torquesForForce(g, t, p, f, tau));
    const glm::dvec3 expect = glm::transpose(jacobianByDifferences(g, t)) * f;
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(tau[i], expect[i], 1e-5 * (1.0 + std::abs(expect[i]))) << i;
  }
  glm::dvec3 theta, tau;
  ASSERT_TRUE(falcon::inverse(g, {12, -8, 115}, theta));
  glm::dvec3 p;
  ASSERT_TRUE(falcon::forward(g, theta, p));
  ASSERT_TRUE(falcon::torquesForForce(g, theta, p, f, tau));
  int16_t m[3];
  falcon::motorCommands(g, tau * 1e6, m);  // saturates, keeping the ratio
  const double mx = std::max({std::abs(double(m[0])), std::abs(double(m[1])), std::abs(double(m[2]))});
  EXPECT_EQ(mx, g.max_motor_count);
  EXPECT_NEAR(double(m[1]) / double(m[0]), tau[1] / tau[0], 2e-3 * std::abs(tau[1] / tau[0]) + 1e-3);
}

TEST(FalconConfig, DefaultsResolveTheFirmwarePathAndRejectBadFields) {
  const UsbProbeConfig c = UsbProbeConfig::parse(R"({"backend": "falcon", "firmware": "fw/novint.bin"})", "f.json", "/etc/x");
  EXPECT_EQ(c.vendor_id, 0x0403);
  EXPECT_EQ(c.product_id, 0xcb48);
  EXPECT_EQ(c.firmware, "/etc/x/fw/novint.bin");
  EXPECT_EQ(c.out_endpoint, 0x02);
  EXPECT_THROW(UsbProbeConfig::parse(R"({"backend": "usb", "vendor_id": 1, "product_id": 2, "firmware": "x"})", "u.json", "."),
               InputError);
  EXPECT_THROW(UsbProbeConfig::parse(R"({"backend": "usb", "vendor_id": 1, "product_id": 2, "in_endpoint": "0x01"})", "u.json", "."),
               InputError);
  EXPECT_THROW(UsbProbeConfig::parse(R"({"backend": "falcon", "geometry": {"lower_arm_mm": -3}})", "f.json", "."), InputError);
  try {
    UsbProbeConfig::parse(R"({"backend": "usb", "product_id": 2})", "u.json", ".");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("vendor_id"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("u.json"), std::string::npos) << e.what();
  }
  const UsbProbeConfig shipped = UsbProbeConfig::load(std::string(MICROSIM_SOURCE_DIR) + "/config/devices/novint_falcon.json");
  EXPECT_EQ(shipped.backend, "falcon");
}

// A Falcon emulator with a known firmware image, and the backend driving it.
struct Rig {
  test::TempDir dir;
  std::vector<uint8_t> image;
  FalconEmulator* emu = nullptr;
  std::unique_ptr<FalconProbe> probe;
  explicit Rig(bool with_file = true) {
    std::mt19937 rng(7);
    image.resize(1500);
    for (uint8_t& b : image) b = uint8_t(rng());
    const std::string fw = dir.file("novint.bin");
    std::ofstream(fw, std::ios::binary).write(reinterpret_cast<const char*>(image.data()), std::streamsize(image.size()));
    auto e = std::make_unique<FalconEmulator>(falcon::Geometry{}, image);
    emu = e.get();
    UsbProbeConfig c = UsbProbeConfig::parse(R"({"backend": "falcon", "timeout_ms": 50})", "f.json", ".");
    if (with_file) c.firmware = fw;
    probe = std::make_unique<FalconProbe>(c, std::move(e));
  }
  // A homed Falcon with its grip at p, opened and streaming: the first good state in s.
  void startHomedAt(const glm::dvec3& p, ProbeState& s) {
    emu->setGrip(p);
    emu->setHomed(7);
    ASSERT_NO_THROW(probe->open());
    ASSERT_EQ(readUntil([](IoStatus st) { return st == IoStatus::kOk; }, s), IoStatus::kOk);
  }
  // Reads as the haptic loop does until pred(status) or the time is up.
  IoStatus readUntil(const std::function<bool(IoStatus)>& pred, ProbeState& s, std::chrono::milliseconds limit = 3s) {
    const auto end = std::chrono::steady_clock::now() + limit;
    IoStatus st = IoStatus::kNoData;
    while (std::chrono::steady_clock::now() < end) {
      st = probe->read(s, monotonicNs());
      if (pred(st)) return st;
      std::this_thread::sleep_for(1ms);
    }
    return st;
  }
};

TEST(FalconProbe, LoadsTheFirmwareThenReportsNotHomedThenThePosition) {
  Rig r;
  r.emu->setGrip({10, -5, 110}, 0x1);
  ASSERT_NO_THROW(r.probe->open());
  EXPECT_TRUE(r.emu->firmwareRunning());
  EXPECT_EQ(r.emu->firmwareBytesReceived(), r.image.size());
  EXPECT_EQ(r.probe->firmwareLoads(), 1u);
  ProbeState s;
  EXPECT_EQ(r.readUntil([](IoStatus st) { return st == IoStatus::kDeviceFault; }, s), IoStatus::kDeviceFault);
  EXPECT_TRUE(r.emu->lastCommand().homing);  // the backend asks the firmware to home
  r.emu->setHomed(7);
  ASSERT_EQ(r.readUntil([](IoStatus st) { return st == IoStatus::kOk; }, s), IoStatus::kOk);
  EXPECT_NEAR(s.position_mm.x, 10.0, 0.2);
  EXPECT_NEAR(s.position_mm.y, -5.0, 0.2);
  EXPECT_NEAR(s.position_mm.z, 110.0, 0.2);
  EXPECT_EQ(s.buttons, kButtonCut);
  // Arms placed by encoder counts alone: the probe reports where libnifalcon's lengths
  // put the grip, one lower arm from each elbow.
  const std::array<int16_t, 3> enc{-300, -650, -480};
  r.emu->setEncoders(enc);
  ASSERT_TRUE(test::eventually([&] {
    return r.probe->read(s, monotonicNs()) == IoStatus::kOk && glm::length(s.position_mm - glm::dvec3(10, -5, 110)) > 1.0;
  }));
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(glm::length(s.position_mm - publishedElbow(i, publishedAngle(enc[size_t(i)]))), kB, 1e-6) << i;
}

TEST(FalconProbe, CommandsTheForceThroughTheJacobianClampedToTheDevice) {
  Rig r;
  ProbeState s;
  // The arms held at encoder counts (no inverse kinematics anywhere in this test).
  const std::array<int16_t, 3> enc{-400, -250, -520};
  r.emu->setEncoders(enc);
  ASSERT_NO_FATAL_FAILURE(r.startHomedAt({5, 8, 120}, s));
  const falcon::Geometry g;
  const glm::dvec3 theta(publishedAngle(enc[0]), publishedAngle(enc[1]), publishedAngle(enc[2]));
  // The force the emulated arms feel from the motor commands they receive: F from
  // tau = J^T F, J by finite differences of the forward kinematics.
  const glm::dmat3 jt_inverse = glm::inverse(glm::transpose(jacobianByDifferences(g, theta)));
  const auto felt = [&]() {
    const falcon::Command c = r.emu->lastCommand();
    glm::dvec3 tau;
    for (int i = 0; i < 3; ++i) tau[i] = c.motor[i] * g.newton_mm_per_count;
    return jt_inverse * tau;
  };
  // Commands a force each millisecond, as the haptic loop would, until the emulated
  // arms feel what `reached` asks for; every force felt on the way is within the limit.
  const double limit = r.probe->capabilities().max_force_n;
  const auto holdUntil = [&](const glm::dvec3& f, const std::function<bool(glm::dvec3)>& reached) {
    return test::eventually([&] {
      EXPECT_EQ(r.probe->write(ProbeCommand{f}), IoStatus::kOk);
      const glm::dvec3 now = felt();
      EXPECT_LE(glm::length(now), limit + 0.05);
      return reached(now);
    });
  };
  const glm::dvec3 f(1.0, -2.0, 1.5);
  EXPECT_TRUE(holdUntil(f, [&](glm::dvec3 felt_n) { return glm::length(felt_n - f) < 0.05; }));
  EXPECT_TRUE(holdUntil(glm::dvec3(0, 0, 500), [&](glm::dvec3 felt_n) { return glm::length(felt_n) > limit - 0.5; }));
  r.probe->setSafe();
  EXPECT_TRUE(test::eventually([&] { return glm::length(felt()) == 0.0; }));
}

TEST(FalconProbe, HapticSilenceZeroesTheForceAndMalformedFramesAreReported) {
  Rig r;
  ProbeState s;
  ASSERT_NO_FATAL_FAILURE(r.startHomedAt({0, 0, 110}, s));
  // While the haptic thread publishes, the force goes out ...
  EXPECT_TRUE(test::eventually([&] {
    EXPECT_EQ(r.probe->write(ProbeCommand{glm::dvec3(0, 0, 2)}), IoStatus::kOk);
    return r.emu->lastCommand().motor[0] != 0;
  }));
  // ... and once it stops, the device thread's watchdog zeroes it.
  EXPECT_TRUE(test::eventually([&] {
    const falcon::Command c = r.emu->lastCommand();
    return c.motor[0] == 0 && c.motor[1] == 0 && c.motor[2] == 0 && r.probe->watchdogStops() >= 1;
  }));
  r.emu->corruptNextReply();
  EXPECT_EQ(r.readUntil([](IoStatus st) { return st == IoStatus::kMalformed; }, s), IoStatus::kMalformed);
  EXPECT_GE(r.probe->malformed(), 1u);
}

TEST(FalconProbe, UnplugIsReportedAndReplugReloadsTheFirmware) {
  Rig r;
  ProbeState s;
  ASSERT_NO_FATAL_FAILURE(r.startHomedAt({0, 0, 110}, s));
  r.emu->unplug();
  EXPECT_EQ(r.readUntil([](IoStatus st) { return st == IoStatus::kDisconnected; }, s), IoStatus::kDisconnected);
  EXPECT_FALSE(r.emu->firmwareRunning());
  r.emu->plugIn();
  r.emu->setHomed(7);
  EXPECT_EQ(r.readUntil([](IoStatus st) { return st == IoStatus::kOk; }, s, 5s), IoStatus::kOk);
  EXPECT_EQ(r.probe->reconnects(), 1u);
  EXPECT_EQ(r.probe->firmwareLoads(), 2u);
  EXPECT_EQ(r.emu->firmwareLoads(), 2);
}

TEST(FalconProbe, FirmwareProblemsAreClearErrors) {
  {
    Rig r(/*with_file=*/false);
    try {
      r.probe->open();
      FAIL() << "opened without firmware";
    } catch (const DeviceError& e) {
      EXPECT_NE(std::string(e.what()).find("--firmware"), std::string::npos) << e.what();
    }
  }
  {
    Rig r;
    r.emu->corruptFirmwareEcho(true);
    try {
      r.probe->open();
      FAIL() << "accepted a corrupted upload";
    } catch (const DeviceError& e) {
      EXPECT_NE(std::string(e.what()).find("echo mismatch"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(falcon::readFirmware("/nonexistent/novint.bin"), DeviceError);
}

}  // namespace
}  // namespace microsim

#include <gtest/gtest.h>

#include "devices/gpio.h"
#include "devices/sim_probe.h"
#include "devices/usb_protocol.h"

namespace microsim {
namespace {

using namespace usbproto;

std::array<uint8_t, kStateBytes> state(uint8_t seq, int32_t x = 1000) {
  StatePacket p;
  p.seq = seq;
  p.position_um[0] = x;
  p.position_um[2] = -250;
  p.buttons = 1;
  std::array<uint8_t, kStateBytes> b;
  encodeState(p, b);
  return b;
}

TEST(UsbProtocol, Crc16MatchesTheCcittFalseCheckValue) {
  const uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(crc16(check), 0x29B1);
}

TEST(UsbProtocol, StatePacketsRoundTrip) {
  StateDecoder d;
  StatePacket p;
  ASSERT_EQ(d.decode(state(7, 123456), p), IoStatus::kOk);
  EXPECT_EQ(p.seq, 7);
  EXPECT_EQ(p.position_um[0], 123456);
  EXPECT_EQ(p.position_um[2], -250);
  EXPECT_EQ(p.buttons, 1);
}

TEST(UsbProtocol, BadPacketsAreRejectedAndCounted) {
  StateDecoder d;
  StatePacket p;
  auto b = state(1);
  EXPECT_EQ(d.decode(std::span(b).first(20), p), IoStatus::kMalformed);  // short
  b[10] ^= 0x01;
  EXPECT_EQ(d.decode(b, p), IoStatus::kMalformed);  // CRC
  b = state(1);
  b[0] = 0;
  EXPECT_EQ(d.decode(b, p), IoStatus::kMalformed);  // sync
  b = state(1);
  b[2] = kTypeForce;
  EXPECT_EQ(d.decode(b, p), IoStatus::kMalformed);  // type (and then the CRC would not match either)
  EXPECT_EQ(d.counters().short_packets, 1u);
  EXPECT_EQ(d.counters().bad_crc, 1u);
  EXPECT_EQ(d.counters().bad_sync, 1u);
  EXPECT_EQ(d.counters().bad_type, 1u);
}

TEST(UsbProtocol, SequenceNumbersMustAdvance) {
  StateDecoder d;
  StatePacket p;
  ASSERT_EQ(d.decode(state(250), p), IoStatus::kOk);
  EXPECT_EQ(d.decode(state(250), p), IoStatus::kMalformed);  // repeat
  EXPECT_EQ(d.decode(state(249), p), IoStatus::kMalformed);  // older
  ASSERT_EQ(d.decode(state(253), p), IoStatus::kOk);         // two lost
  ASSERT_EQ(d.decode(state(2), p), IoStatus::kOk);           // wraps, four lost
  EXPECT_EQ(d.counters().out_of_order, 2u);
  EXPECT_EQ(d.counters().lost, 6u);
}

TEST(UsbProtocol, ForceCommandsSaturateAndCarryTheirCrc) {
  std::array<uint8_t, kForceBytes> f;
  encodeForce(9, {1.25, -40.0, std::nan("")}, true, f);
  EXPECT_EQ(f[3], 9);
  EXPECT_EQ(int16_t(f[4] | f[5] << 8), 1250);
  EXPECT_EQ(int16_t(f[6] | f[7] << 8), -32768);
  EXPECT_EQ(int16_t(f[8] | f[9] << 8), 0);
  EXPECT_EQ(crc16(std::span<const uint8_t>(f.data(), 14)), uint16_t(f[14] | f[15] << 8));
}

TEST(Gpio, DebouncingIgnoresBounces) {
  Debouncer d(3);
  const bool raw[] = {true, false, true, true, true, true, false, true, false, false, false};
  const bool want[] = {false, false, false, false, true, true, true, true, true, true, false};
  for (size_t i = 0; i < std::size(raw); ++i) EXPECT_EQ(d.update(raw[i]), want[i]) << i;
}

TEST(Gpio, PanelGatesCutsByTheFootswitchAddsTheClutchTogglesTheTickLineAndRaisesTheFaultLine) {
  auto foot = std::make_unique<FakeGpioLine>(), clutch = std::make_unique<FakeGpioLine>(),
       tick = std::make_unique<FakeGpioLine>(), fault = std::make_unique<FakeGpioLine>();
  FakeGpioLine *f = foot.get(), *c = clutch.get(), *t = tick.get(), *x = fault.get();
  auto sim = std::make_unique<SimProbe>(ProbeScript::parse(R"({"waypoints": [{"position_mm": [1, 2, 3]}]})", "s"));
  GpioPanel panel(std::move(sim), std::move(foot), std::move(clutch), std::move(tick), std::move(fault), 2);
  panel.open();
  ProbeState s;
  f->value = 1;
  for (int k = 0; k < 4; ++k) ASSERT_EQ(panel.read(s, k * 1000000), IoStatus::kOk);
  EXPECT_TRUE(s.buttons & kButtonCut);
  EXPECT_FALSE(s.buttons & kButtonClutch);
  EXPECT_EQ(t->writes, 4u);  // once per tick, alternating
  EXPECT_EQ(t->value, 0);
  panel.setSafe();
  EXPECT_EQ(x->value, 1);
  (void)panel.write(ProbeCommand{});
  EXPECT_EQ(x->value, 0);
  // The footswitch is the cut button: released, no cut, though the script cuts.
  auto cutting = std::make_unique<SimProbe>(
      ProbeScript::parse(R"({"waypoints": [{"position_mm": [1, 2, 3], "cut": true}]})", "s"));
  auto pedal = std::make_unique<FakeGpioLine>();
  FakeGpioLine* p = pedal.get();
  GpioPanel gated(std::move(cutting), std::move(pedal), nullptr, nullptr, nullptr, 2);
  gated.open();
  for (int k = 0; k < 4; ++k) ASSERT_EQ(gated.read(s, k * 1000000), IoStatus::kOk);
  EXPECT_FALSE(s.buttons & kButtonCut);
  p->value = 1;
  for (int k = 4; k < 8; ++k) ASSERT_EQ(gated.read(s, k * 1000000), IoStatus::kOk);
  EXPECT_TRUE(s.buttons & kButtonCut);
  c->fail = true;  // a line failure is counted, never fatal
  (void)panel.read(s, 5000000);
  EXPECT_EQ(panel.lineErrors(), 1u);
}

TEST(Gpio, TheIrrigationPedalHoldsTheIrrigateButtonAfterItsDebounce) {
  auto line = std::make_unique<FakeGpioLine>();
  FakeGpioLine* pedal = line.get();
  auto sim = std::make_unique<SimProbe>(ProbeScript::parse(R"({"waypoints": [{"position_mm": [1, 2, 3]}]})", "s"));
  GpioPanel panel(std::move(sim), nullptr, nullptr, nullptr, nullptr, 2, std::move(line));
  panel.open();
  ProbeState s;
  for (int k = 0; k < 4; ++k) ASSERT_EQ(panel.read(s, k * 1000000), IoStatus::kOk);
  EXPECT_FALSE(s.buttons & kButtonIrrigate);
  pedal->value = 1;
  ASSERT_EQ(panel.read(s, 5000000), IoStatus::kOk);
  EXPECT_FALSE(s.buttons & kButtonIrrigate) << "a bounce is not a press";
  for (int k = 6; k < 9; ++k) ASSERT_EQ(panel.read(s, k * 1000000), IoStatus::kOk);
  EXPECT_TRUE(s.buttons & kButtonIrrigate);
  EXPECT_FALSE(s.buttons & kButtonCut) << "only the rinse";
  pedal->value = 0;
  for (int k = 9; k < 13; ++k) ASSERT_EQ(panel.read(s, k * 1000000), IoStatus::kOk);
  EXPECT_FALSE(s.buttons & kButtonIrrigate);
}

TEST(Gpio, MissingChipsAreReportedClearly) {
  try {
    openGpioLine({"gpiochip-that-does-not-exist", "footswitch", -1, false}, false, "microsim");
    FAIL();
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("gpiochip-that-does-not-exist"), std::string::npos);
  }
}

}  // namespace
}  // namespace microsim

#pragma once
// The connection upkeep that every USB backend's device thread does on each pass, in
// one place: while the port is closed, try to bring the device back on a hotplug
// arrival or every retry period; while it is open, pump its events and notice when
// the device is lost; on shutdown, leave it commanded to zero. Device thread only
// (never the haptic thread): pumps and sleeps, and does not allocate.
#include <cstdint>
#include <functional>
#include <span>

#include "devices/usb_port.h"

namespace microsim {

struct PortUpkeep {
  int64_t retry_ns = 200'000'000;  // reconnect attempts this far apart without a hotplug arrival
  int closed_pump_us = 0;          // pump this long while closed (libusb delivers hotplug events there)
  int open_pump_us = 1000;         // pump this long per pass while open
  int64_t last_try_ns = 0;         // when the last attempt was (0: at once)

  // One pass. `connect` brings the device up (false: not yet); `changed(connected)`
  // tells the probe's snapshot. Returns true when the port is open and the pass may
  // stream; false when the device is away, was just lost, or was just reconnected (the
  // next pass streams).
  bool keep(UsbPort& port, const std::function<bool()>& connect, const std::function<void(bool)>& changed);

  // Sends the device's zero command, retrying a busy port a few times, then lets it
  // drain: the device is left unpowered rather than at its last command.
  static void sendFinal(UsbPort& port, std::span<const uint8_t> zero_command);
};

}  // namespace microsim

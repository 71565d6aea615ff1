#include "devices/port_upkeep.h"

#include <chrono>
#include <thread>

#include "devices/clock.h"

namespace microsim {

bool PortUpkeep::keep(UsbPort& port, const std::function<bool()>& connect, const std::function<void(bool)>& changed) {
  if (!port.isOpen()) {
    if (closed_pump_us > 0) port.pump(closed_pump_us);
    const int64_t now = monotonicNs();
    if (port.takeArrival() || now - last_try_ns > retry_ns) {
      last_try_ns = now;
      if (connect()) {
        changed(true);
        return false;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    return false;
  }
  port.pump(open_pump_us);
  if (port.lost()) {
    port.close();
    changed(false);
    last_try_ns = monotonicNs();
    return false;
  }
  return true;
}

void PortUpkeep::sendFinal(UsbPort& port, std::span<const uint8_t> zero_command) {
  constexpr int kTries = 20;  // a port still busy with the last command
  for (int i = 0; i < kTries && !port.send(zero_command); ++i) port.pump(1000);
  port.pump(2000);
}

}  // namespace microsim

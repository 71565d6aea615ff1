// Fuzzes the HID report decoder and force encoder against the shipped device maps:
// the first byte picks the map, the rest is one input report.
#include <array>
#include <span>
#include <string>

#include "devices/hid_map.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::array<microsim::HidMap, 3> maps = [] {
    const std::string d = MICROSIM_CONFIG_DIR "/devices/";
    return std::array<microsim::HidMap, 3>{microsim::HidMap::load(d + "spacemouse_classic.json"),
                                           microsim::HidMap::load(d + "spacemouse_modern.json"),
                                           microsim::HidMap::load(d + "generic_force_probe.json")};
  }();
  if (size < 1) return 0;
  const microsim::HidMap& m = maps[data[0] % maps.size()];
  microsim::HidInput in;
  (void)microsim::decodeHidReport(m, std::span<const uint8_t>(data + 1, size - 1), in);
  uint8_t out[64];
  (void)microsim::encodeHidForce(m, {in.axes[0], in.axes[1], in.axes[2]}, out);
  return 0;
}

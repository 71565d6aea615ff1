// Fuzzes every configuration parser: transfer functions, tissue tables, probe
// scripts, scenarios, HID device maps, USB/Falcon device configs (with their calibration
// blocks), instrument tables and probe-test scripts. The first byte picks the parser.
#include <string_view>

#include "devices/hid_map.h"
#include "devices/sim_probe.h"
#include "devices/usb_config.h"
#include "render/transfer_function.h"
#include "rt/bench/bench_settings.h"
#include "rt/sim/scenario.h"
#include "scene/error.h"
#include "scene/instruments/instrument.h"
#include "scene/tissue.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
  try {
    switch (data[0] % 8) {
      case 0: {
        microsim::TransferFunction tf = microsim::TransferFunction::parse(text, "fuzz-tf.json");
        (void)tf.maxAlpha(0, 255, ~0u);
        break;
      }
      case 1: (void)microsim::TissueTable::parse(text, "fuzz-tissues.json"); break;
      case 2: {
        const microsim::ProbeScript s = microsim::ProbeScript::parse(text, "fuzz-probe.json");
        if (s.waypoints.size() < 64) {
          microsim::SimProbe p(s);
          p.open();
          microsim::ProbeState st;
          for (int64_t t = 0; t < 5; ++t) (void)p.read(st, t * 1000000);
        }
        break;
      }
      case 3: (void)microsim::parseScenario(text, "fuzz-scenario.json", "/nonexistent"); break;
      case 4: (void)microsim::HidMap::parse(text, "fuzz-hid.json"); break;
      case 5: (void)microsim::UsbProbeConfig::parse(text, "fuzz-usb.json", "/nonexistent"); break;
      case 6: (void)microsim::InstrumentTable::parse(text, "fuzz-instruments.json"); break;
      case 7: (void)microsim::bench::BenchSettings::parse(text, "fuzz-bench.json"); break;
    }
  } catch (const microsim::InputError&) {
  }
  return 0;
}

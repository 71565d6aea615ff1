#include "rt/sim/session_devices.h"

#include <string>

#include "devices/probe_factory.h"
#include "devices/sim_probe.h"
#include "rt/record/replay_probe.h"
#include "rt/sim/config_dir.h"
#include "scene/error.h"

namespace microsim {
namespace {

// One of the scenario's lines, or none where it names none; a line that will not open
// is reported by its role ("footswitch line", "zoom_in pedal") and its chip and offset.
class LineOpener {
 public:
  explicit LineOpener(const GpioLineOpener& open) : open_(open) {}

  std::unique_ptr<GpioLine> operator()(const std::optional<GpioLineSpec>& l, bool output, const std::string& role) const {
    if (!l) return nullptr;
    try {
      return open_ ? open_(*l, output) : openGpioLine(*l, output, "microsim");
    } catch (const DeviceError& e) {
      throw DeviceError("the scenario's GPIO " + role + " (" + l->describe() + "): " + e.what());
    }
  }

 private:
  const GpioLineOpener& open_;
};

}  // namespace

std::unique_ptr<Probe> makeSessionProbe(const SimOptions& o, const Scenario& sc, const glm::dvec3& extent_mm, MouseInput& mouse) {
  if (o.device == "sim") {
    ProbeScript script = ProbeScript::load(o.probe_script.empty() ? sc.probe_script : o.probe_script);
    if (o.loop_script) script.loop = true;
    return std::make_unique<SimProbe>(std::move(script));
  }
  if (o.device.rfind("replay:", 0) == 0) {
    const std::string file = o.device.substr(7);
    if (file.empty()) throw InputError("--device", "replay:FILE needs a recording (microsim run --record FILE)");
    return std::make_unique<ReplayProbe>(file, o.loop_script);
  }
  if (o.device == "mouse") {
    if (o.headless) throw InputError("--device mouse", "the mouse needs a window (drop --headless)");
    return std::make_unique<MouseProbe>(mouse, glm::dvec3(0.0), extent_mm);
  }
  if (isDeviceKind(o.device)) {
    const std::string file = !o.device_config.empty() || o.device == "hid"
                                 ? o.device_config
                                 : shippedConfig(o.device == "usb" ? "devices/microsim_usb_probe.json" : "devices/novint_falcon.json");
    return makeDeviceProbe(o.device, file, o.device_path, o.firmware).probe;
  }
  throw InputError("--device", "'" + o.device +
                                   "' is not a probe this build knows (sim, mouse, hid, usb, falcon, falcon-emulator, replay:FILE)");
}

std::unique_ptr<Probe> withGpioPanel(std::unique_ptr<Probe> probe, const GpioPanelSpec& spec, const GpioLineOpener& open_line) {
  const LineOpener line(open_line);
  // In this order, so that the first bad line is the one reported.
  auto foot = line(spec.footswitch, false, "footswitch line");
  auto clutch = line(spec.clutch, false, "clutch line");
  auto tick = line(spec.tick, true, "tick line");
  auto fault = line(spec.fault, true, "fault line");
  auto irrigate = line(spec.irrigate, false, "irrigate line");
  return std::make_unique<GpioPanel>(std::move(probe), std::move(foot), std::move(clutch), std::move(tick), std::move(fault),
                                     spec.debounce_ticks, std::move(irrigate));
}

std::unique_ptr<MicroscopePedals> microscopePedals(const GpioPanelSpec& spec, const GpioLineOpener& open_line) {
  const LineOpener line(open_line);
  auto zi = line(spec.zoom_in, false, "zoom_in pedal");
  auto zo = line(spec.zoom_out, false, "zoom_out pedal");
  auto fi = line(spec.focus_in, false, "focus_in pedal");
  auto fo = line(spec.focus_out, false, "focus_out pedal");
  return std::make_unique<MicroscopePedals>(std::move(zi), std::move(zo), std::move(fi), std::move(fo));
}

}  // namespace microsim

#include "devices/probe_factory.h"

#include "devices/falcon_emulator.h"
#include "devices/falcon_probe.h"
#include "devices/hid_probe.h"
#include "devices/usb_config.h"
#include "devices/usb_probe.h"
#include "scene/error.h"

namespace microsim {

namespace {
constexpr uint8_t kAllArmsHomed = 0b111;  // the homing mask's bits 0-2
}

bool isDeviceKind(const std::string& kind) noexcept {
  return kind == "hid" || kind == "usb" || kind == "falcon" || kind == "falcon-emulator";
}

DeviceProbe makeDeviceProbe(const std::string& kind, const std::string& file, const std::string& device_path,
                            const std::string& firmware) {
  DeviceProbe out;
  if (kind == "hid") {
    if (file.empty()) throw InputError("--device hid", "needs --device-config FILE (see config/devices/)");
    HidMap map = HidMap::load(file);
    out.backend = "hid";
    out.calibration = map.calibration;
    auto hid = std::make_unique<HidProbe>(std::move(map), device_path);
    out.hid = hid.get();
    out.probe = withCalibration(std::move(hid), out.calibration);
    return out;
  }
  if (!isDeviceKind(kind)) throw InputError("--device", "'" + kind + "' is not a device backend (" + kDeviceKinds + ")");
  const std::string backend = kind == "usb" ? "usb" : "falcon";
  UsbProbeConfig cfg = UsbProbeConfig::load(file);
  if (cfg.backend != backend)
    throw InputError(file, "field 'backend': is \"" + cfg.backend + "\", but --device " + kind + " was asked for");
  if (!firmware.empty()) cfg.firmware = firmware;
  out.backend = backend;
  out.calibration = cfg.calibration;
  std::unique_ptr<Probe> p;
  if (kind == "usb") {
    p = std::make_unique<UsbProbe>(std::move(cfg));
  } else if (kind == "falcon") {
    p = std::make_unique<FalconProbe>(std::move(cfg));
  } else {
    // A Falcon as built: the published linkage and motor figures, whatever the config
    // says of them (a config's own figures are what a bench run checks), homed, its
    // firmware running, the grip at rest in the middle of the config's workspace.
    auto emu = std::make_unique<FalconEmulator>(falcon::Geometry{});
    emu->setFirmwareRunning();
    emu->setHomed(kAllArmsHomed);
    emu->setGrip(0.5 * (cfg.workspace_min_mm + cfg.workspace_max_mm));
    out.emulator = emu.get();
    p = std::make_unique<FalconProbe>(std::move(cfg), std::move(emu));
  }
  out.probe = withCalibration(std::move(p), out.calibration);
  return out;
}

}  // namespace microsim

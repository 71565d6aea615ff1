#pragma once
// Opens a hardware probe backend by name from its device config, as `run`, `timing`
// and `probe-test` do: hid, usb, falcon, or falcon-emulator (the Falcon backend
// against its USB-level emulator, homed with its firmware running). The probe comes
// wrapped in the config's calibration (devices/calibration.h). Setup time: allocates,
// throws InputError for a bad choice or config; the probe is not yet opened.
#include <memory>
#include <string>

#include "devices/calibration.h"
#include "devices/probe.h"

namespace microsim {

class FalconEmulator;
class HidProbe;

struct DeviceProbe {
  std::unique_ptr<Probe> probe;
  std::string backend;                 // hid, usb or falcon (the config's)
  ProbeCalibration calibration;        // the config's, already applied to probe
  FalconEmulator* emulator = nullptr;  // falcon-emulator: the emulated device, owned by probe
  HidProbe* hid = nullptr;             // hid: the backend, owned by probe
};

inline constexpr const char* kDeviceKinds = "hid, usb, falcon, falcon-emulator";
bool isDeviceKind(const std::string& kind) noexcept;

// config_file: the device config (required for hid; the caller gives the shipped default
// for usb and falcon). device_path: hid's hidraw node, or "" to find it by the config.
// firmware: falcon, overriding the config's when not empty.
DeviceProbe makeDeviceProbe(const std::string& kind, const std::string& config_file, const std::string& device_path,
                            const std::string& firmware);

}  // namespace microsim

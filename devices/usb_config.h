#pragma once
// Configs for the libusb probe backends, from config/devices/*.json:
//
//   { "name": "...", "backend": "usb",            // microsim USB probe protocol
//     "vendor_id": "0x1209", "product_id": "0x4d54", "interface": 0,
//     "transfer": "interrupt" | "bulk", "in_endpoint": "0x81", "out_endpoint": "0x01",
//     "in_flight": 2,                              // IN transfers kept submitted
//     "force_output": true,                        // false: a passive (encoder-only) probe
//     "timeout_ms": 10,                            // no valid state this long: timeout
//     "workspace_mm": [[..], [..]], "max_force_n": 4, "max_stiffness_n_per_mm": 2 }
//
//   { "name": "Novint Falcon", "backend": "falcon",
//     "vendor_id": "0x0403", "product_id": "0xcb48",
//     "firmware": "novint.bin",                    // user-supplied; relative to this file,
//                                                  // absolute, or "~/..."; --firmware overrides
//     "timeout_ms": 10, "max_force_n": 8.9, "max_stiffness_n_per_mm": 1.5,
//     "geometry": {"upper_arm_mm": 60, "lower_arm_mm": 102.5, "radius_offset_mm": 37.234,
//                  "counts_per_revolution": 9881, "angle_at_zero_deg": 35,
//                  "newton_mm_per_count": 0.1, "max_motor_count": 4096} }   // all optional
//
// Parsing is setup time: allocates, throws InputError naming the file and the field.
#include <glm/glm.hpp>
#include <string>
#include <string_view>

#include "devices/calibration.h"
#include "devices/falcon_kinematics.h"
#include "devices/usb_port.h"

namespace microsim {

struct UsbProbeConfig {
  std::string name, backend;  // backend: "usb" or "falcon"
  uint16_t vendor_id = 0, product_id = 0;
  uint8_t interface_number = 0;
  UsbEndpointType transfer = UsbEndpointType::kInterrupt;
  uint8_t in_endpoint = 0x81, out_endpoint = 0x01;
  int in_flight = 2;
  bool force_output = true;
  double timeout_ms = 10.0;
  glm::dvec3 workspace_min_mm{-60.0}, workspace_max_mm{60.0};
  double max_force_n = 4.0, max_stiffness_n_per_mm = 2.0;
  std::string firmware;  // falcon: resolved path of the firmware file (may be empty)
  falcon::Geometry geometry;  // falcon: linkage, encoder and motor calibration
  ProbeCalibration calibration;  // the config's "calibration" block (devices/calibration.h)

  // dir: the folder relative firmware paths are resolved against.
  static UsbProbeConfig parse(std::string_view text, const std::string& source, const std::string& dir);
  static UsbProbeConfig load(const std::string& path);
};

// The backend a device config names ("hid", "usb", "falcon"); throws InputError.
std::string deviceConfigBackend(const std::string& path);

}  // namespace microsim

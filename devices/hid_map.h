#pragma once
// A generic HID probe's report mapping, from config/devices/*.json: which device it
// matches (vendor/product id, usage page), and where each axis and button sits in
// which input report (report id, byte offset, type, scale, sign), plus an optional
// output report for force or LEDs. Parsing is setup time (throws InputError naming
// the file and field); decoding a report is noexcept, allocation-free and bounded by
// the map's size: safe on the haptic thread.
//
//   { "name": "...", "backend": "hid",
//     "match": [{"vendor_id": "0x256f", "product_id": "0xc62b"}],
//     "usage_page": 1, "usage": 8,
//     "mode": "rate" | "position",          // rate: axes are velocities (SpaceMouse)
//     "rate_mm_s": 200,                     // rate mode: mm/s at full deflection (value 1.0)
//     "workspace_mm": [[x0, y0, z0], [x1, y1, z1]],
//     "max_force_n": 0,                     // 0: no force output
//     "reports": [ {"id": 1, "length": 7, "axes": [{"axis": "x", "offset": 1, "type": "int16", "scale": 0.002857}],
//                   "buttons": [{"offset": 1, "bit": 0, "button": "cut"}]} ],
//     "output": {"id": 2, "length": 7, "force": [{"axis": "x", "offset": 1, "type": "int16", "scale": 1000}]} }
// Axes: x, y, z (translation), rx, ry, rz (rotation, radians per second in rate mode);
// types: int8, uint8, int16, uint16, int32 (little-endian); scale: units per count
// (a negative scale flips the sign). Buttons: cut, clutch.
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "devices/calibration.h"
#include "devices/probe.h"

namespace microsim {

enum class FieldType : uint8_t { kInt8, kUint8, kInt16, kUint16, kInt32 };

struct HidField {
  int axis = 0;  // 0..5: x y z rx ry rz
  int offset = 0;
  FieldType type = FieldType::kInt16;
  double scale = 1.0;
};

struct HidButton {
  int offset = 0, bit = 0;
  uint32_t button = kButtonCut;
};

struct HidReportLayout {
  uint8_t id = 0;  // 0: the device uses no report ids
  int length = 0;  // bytes including the id byte when id != 0
  std::vector<HidField> axes;
  std::vector<HidButton> buttons;
};

struct HidMatch {
  uint16_t vendor_id = 0, product_id = 0;
};

struct HidMap {
  std::string name;
  std::vector<HidMatch> match;
  int usage_page = -1, usage = -1;  // -1: any
  bool rate_mode = false;
  double rate_mm_s = 200.0;
  glm::dvec3 workspace_min_mm{-50.0}, workspace_max_mm{50.0};
  double max_force_n = 0.0, max_stiffness_n_per_mm = 0.0;
  // A device that streams its reports (a haptic device): no valid report this long is a
  // timeout fault, and the probe goes safe. 0: the device reports only when its state
  // changes (a SpaceMouse), so silence is no fault.
  double timeout_ms = 0.0;
  std::vector<HidReportLayout> reports;
  bool has_output = false;
  HidReportLayout output;  // axes: force components in N times scale -> counts
  ProbeCalibration calibration;  // the config's "calibration" block (devices/calibration.h)

  static HidMap parse(std::string_view json, const std::string& source);
  static HidMap load(const std::string& path);
  bool matches(uint16_t vid, uint16_t pid, int usage_page, int usage) const noexcept;
  int longestReport() const noexcept;
};

// What one or more input reports said. Axes carry the latest value of each axis that
// any report held; `seen` marks which.
struct HidInput {
  std::array<double, 6> axes{};
  std::array<bool, 6> seen{};
  uint32_t buttons = 0;
  bool buttons_seen = false;
};

// Decodes one input report into `in` (kOk), or rejects it: kMalformed for an
// unknown report id or a report shorter than its layout. Never reads past `report`.
[[nodiscard]] IoStatus decodeHidReport(const HidMap& map, std::span<const uint8_t> report, HidInput& in) noexcept;

// Encodes a force command into `out` (length map.output.length); returns bytes
// written, 0 when the map has no output report or `out` is too small.
size_t encodeHidForce(const HidMap& map, glm::dvec3 force_n, std::span<uint8_t> out) noexcept;

}  // namespace microsim

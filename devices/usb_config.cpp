#include "devices/usb_config.h"

#include <cstdlib>

#include "devices/config_fields.h"
#include "scene/error.h"

namespace microsim {

namespace {

std::string folderOf(const std::string& path) {
  const size_t s = path.find_last_of('/');
  return s == std::string::npos ? "." : path.substr(0, s);
}

uint8_t endpoint(const cfg::Object& o, std::string_view key, uint8_t dflt, bool in) {
  if (!o.has(key)) return dflt;
  const uint16_t v = cfg::deviceId(o, key);
  if (v > 0xff || (v & 0x0f) == 0 || (v & 0x70) != 0 || bool(v & 0x80) != in)
    o.fail(key, in ? "expected an IN endpoint address 0x81..0x8f" : "expected an OUT endpoint address 0x01..0x0f");
  return uint8_t(v);
}

// The keys of a USB or Falcon device config (UsbProbeConfig) and of the Falcon's
// linkage (falcon::Geometry).
constexpr std::string_view kUsbKeys[]{"name", "backend", "vendor_id", "product_id", "interface", "transfer", "in_endpoint",
                             "out_endpoint", "in_flight", "force_output", "timeout_ms", "max_force_n",
                             "max_stiffness_n_per_mm", "workspace_mm", "firmware", "geometry", "calibration"};
constexpr std::string_view kGeometryKeys[]{"upper_arm_mm", "lower_arm_mm", "radius_offset_mm", "counts_per_revolution",
                                  "angle_at_zero_deg", "newton_mm_per_count", "max_motor_count"};

}  // namespace

UsbProbeConfig UsbProbeConfig::parse(std::string_view text, const std::string& source, const std::string& dir) {
  const cfg::Json j = cfg::parseObjectText(text, source);
  const cfg::Object p(j, source, "", kUsbKeys);
  UsbProbeConfig c;
  c.backend = p.choice("backend", {"usb", "falcon"}, "");
  if (c.backend.empty()) p.fail("backend", "required: \"usb\" or \"falcon\"");
  const bool falcon = c.backend == "falcon";
  c.name = p.text("name", falcon ? "Novint Falcon" : "USB probe");
  if (falcon) {
    c.vendor_id = p.has("vendor_id") ? cfg::deviceId(p, "vendor_id") : 0x0403;
    c.product_id = p.has("product_id") ? cfg::deviceId(p, "product_id") : 0xcb48;
    c.transfer = UsbEndpointType::kBulk;
    c.in_endpoint = 0x81;
    c.out_endpoint = 0x02;
    c.max_force_n = 8.9;
    c.max_stiffness_n_per_mm = 1.5;
    // The Falcon's reachable box in its own frame (mm; origin at the workspace centre).
    c.workspace_min_mm = glm::dvec3(-60.0, -60.0, 75.0);
    c.workspace_max_mm = glm::dvec3(60.0, 60.0, 175.0);
  } else {
    c.vendor_id = cfg::deviceId(p, "vendor_id");
    c.product_id = cfg::deviceId(p, "product_id");
  }
  c.interface_number = uint8_t(p.integer("interface", 0, 255, 0));
  const std::string t = p.choice("transfer", {"interrupt", "bulk"}, falcon ? "bulk" : "interrupt");
  c.transfer = t == "bulk" ? UsbEndpointType::kBulk : UsbEndpointType::kInterrupt;
  c.in_endpoint = endpoint(p, "in_endpoint", c.in_endpoint, true);
  c.out_endpoint = endpoint(p, "out_endpoint", c.out_endpoint, false);
  c.in_flight = int(p.integer("in_flight", 1, 8, 2));
  c.force_output = p.flag("force_output", c.force_output);
  c.timeout_ms = p.number("timeout_ms", 1, 1000, c.timeout_ms);
  c.max_force_n = p.number("max_force_n", 0, 100, c.max_force_n);
  c.max_stiffness_n_per_mm = p.number("max_stiffness_n_per_mm", 0, 100, c.max_stiffness_n_per_mm);
  if (!c.force_output) c.max_force_n = 0.0;
  cfg::workspace(p, c.workspace_min_mm, c.workspace_max_mm);
  c.calibration = parseCalibration(p);
  if (!falcon && p.has("firmware")) p.fail("firmware", "only the falcon backend loads firmware");
  std::string fw = p.text("firmware", "");
  if (!fw.empty()) {
    if (fw.rfind("~/", 0) == 0) {
      const char* home = std::getenv("HOME");
      fw = std::string(home ? home : "") + fw.substr(1);
    } else if (fw[0] != '/') {
      fw = dir + "/" + fw;
    }
  }
  c.firmware = fw;
  if (p.has("geometry")) {
    if (!falcon) p.fail("geometry", "only the falcon backend has a linkage");
    const cfg::Object g = p.child("geometry", kGeometryKeys);
    falcon::Geometry& k = c.geometry;
    k.upper_arm_mm = g.number("upper_arm_mm", 1, 1000, k.upper_arm_mm);
    k.lower_arm_mm = g.number("lower_arm_mm", 1, 1000, k.lower_arm_mm);
    k.radius_offset_mm = g.number("radius_offset_mm", 0, 1000, k.radius_offset_mm);
    k.counts_per_revolution = g.number("counts_per_revolution", 1, 1e7, k.counts_per_revolution);
    k.angle_at_zero_deg = g.number("angle_at_zero_deg", -360, 360, k.angle_at_zero_deg);
    k.newton_mm_per_count = g.number("newton_mm_per_count", -1e4, 1e4, k.newton_mm_per_count);
    if (k.newton_mm_per_count == 0.0) g.fail("newton_mm_per_count", "must not be 0");
    k.max_motor_count = int(g.integer("max_motor_count", 0, 32767, k.max_motor_count));
  }
  return c;
}

UsbProbeConfig UsbProbeConfig::load(const std::string& path) {
  return parse(cfg::readTextFile(path, "device config"), path, folderOf(path));
}

std::string deviceConfigBackend(const std::string& path) {
  const cfg::Json j = cfg::parseObjectText(cfg::readTextFile(path, "device config"), path);
  if (!j.contains("backend") || !j["backend"].is_string()) throw InputError(path, "field 'backend': required (hid, usb or falcon)");
  return j["backend"].get<std::string>();
}

}  // namespace microsim

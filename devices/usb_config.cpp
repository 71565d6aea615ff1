#include "devices/usb_config.h"

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "devices/config_fields.h"
#include "scene/error.h"

namespace microsim {
using nlohmann::json;

namespace {

std::string readText(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open device config");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string folderOf(const std::string& path) {
  const size_t s = path.find_last_of('/');
  return s == std::string::npos ? "." : path.substr(0, s);
}

uint8_t endpoint(const cfg::Fields& p, const json& j, const char* key, uint8_t dflt, bool in) {
  if (!j.contains(key)) return dflt;
  const uint16_t v = p.id(j, key, "");
  if (v > 0xff || (v & 0x0f) == 0 || (v & 0x70) != 0 || bool(v & 0x80) != in)
    p.fail(key, in ? "expected an IN endpoint address 0x81..0x8f" : "expected an OUT endpoint address 0x01..0x0f");
  return uint8_t(v);
}

}  // namespace

UsbProbeConfig UsbProbeConfig::parse(std::string_view text, const std::string& source, const std::string& dir) {
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw InputError(source, "not a JSON object");
  const cfg::Fields p{source};
  UsbProbeConfig c;
  c.backend = p.str(j, "backend", "");
  if (c.backend != "usb" && c.backend != "falcon") p.fail("backend", "expected \"usb\" or \"falcon\"");
  const bool falcon = c.backend == "falcon";
  c.name = p.str(j, "name", falcon ? "Novint Falcon" : "USB probe");
  if (falcon) {
    c.vendor_id = j.contains("vendor_id") ? p.id(j, "vendor_id", "") : 0x0403;
    c.product_id = j.contains("product_id") ? p.id(j, "product_id", "") : 0xcb48;
    c.transfer = UsbEndpointType::kBulk;
    c.in_endpoint = 0x81;
    c.out_endpoint = 0x02;
    c.max_force_n = 8.9;
    c.max_stiffness_n_per_mm = 1.5;
    // The Falcon's reachable box in its own frame (mm; origin at the workspace centre).
    c.workspace_min_mm = glm::dvec3(-60.0, -60.0, 75.0);
    c.workspace_max_mm = glm::dvec3(60.0, 60.0, 175.0);
  } else {
    c.vendor_id = p.id(j, "vendor_id", "");
    c.product_id = p.id(j, "product_id", "");
  }
  c.interface_number = uint8_t(p.num(j, "interface", "", 0, 255, 0));
  const std::string t = p.str(j, "transfer", falcon ? "bulk" : "interrupt");
  if (t == "bulk") c.transfer = UsbEndpointType::kBulk;
  else if (t == "interrupt") c.transfer = UsbEndpointType::kInterrupt;
  else p.fail("transfer", "expected \"interrupt\" or \"bulk\"");
  c.in_endpoint = endpoint(p, j, "in_endpoint", c.in_endpoint, true);
  c.out_endpoint = endpoint(p, j, "out_endpoint", c.out_endpoint, false);
  c.in_flight = int(p.num(j, "in_flight", "", 1, 8, 2));
  if (j.contains("force_output")) {
    if (!j["force_output"].is_boolean()) p.fail("force_output", "expected true or false");
    c.force_output = j["force_output"].get<bool>();
  }
  c.timeout_ms = p.num(j, "timeout_ms", "", 1, 1000, c.timeout_ms);
  c.max_force_n = p.num(j, "max_force_n", "", 0, 100, c.max_force_n);
  c.max_stiffness_n_per_mm = p.num(j, "max_stiffness_n_per_mm", "", 0, 100, c.max_stiffness_n_per_mm);
  if (!c.force_output) c.max_force_n = 0.0;
  p.workspace(j, c.workspace_min_mm, c.workspace_max_mm);
  std::string fw = p.str(j, "firmware", "");
  if (!falcon && !fw.empty()) p.fail("firmware", "only the falcon backend loads firmware");
  if (!fw.empty()) {
    if (fw.rfind("~/", 0) == 0) {
      const char* home = std::getenv("HOME");
      fw = std::string(home ? home : "") + fw.substr(1);
    } else if (fw[0] != '/') {
      fw = dir + "/" + fw;
    }
  }
  c.firmware = fw;
  if (j.contains("geometry")) {
    if (!falcon) p.fail("geometry", "only the falcon backend has a linkage");
    const json& g = j["geometry"];
    if (!g.is_object()) p.fail("geometry", "expected an object");
    falcon::Geometry& k = c.geometry;
    k.upper_arm_mm = p.num(g, "upper_arm_mm", "geometry.", 1, 1000, k.upper_arm_mm);
    k.lower_arm_mm = p.num(g, "lower_arm_mm", "geometry.", 1, 1000, k.lower_arm_mm);
    k.radius_offset_mm = p.num(g, "radius_offset_mm", "geometry.", 0, 1000, k.radius_offset_mm);
    k.counts_per_revolution = p.num(g, "counts_per_revolution", "geometry.", 1, 1e7, k.counts_per_revolution);
    k.angle_at_zero_deg = p.num(g, "angle_at_zero_deg", "geometry.", -360, 360, k.angle_at_zero_deg);
    k.newton_mm_per_count = p.num(g, "newton_mm_per_count", "geometry.", -1e4, 1e4, k.newton_mm_per_count);
    if (k.newton_mm_per_count == 0.0) p.fail("geometry.newton_mm_per_count", "must not be 0");
    k.max_motor_count = int(p.num(g, "max_motor_count", "geometry.", 0, 32767, k.max_motor_count));
  }
  return c;
}

UsbProbeConfig UsbProbeConfig::load(const std::string& path) { return parse(readText(path), path, folderOf(path)); }

std::string deviceConfigBackend(const std::string& path) {
  const json j = json::parse(readText(path), nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw InputError(path, "not a JSON object");
  if (!j.contains("backend") || !j["backend"].is_string()) throw InputError(path, "field 'backend': required (hid, usb or falcon)");
  return j["backend"].get<std::string>();
}

}  // namespace microsim

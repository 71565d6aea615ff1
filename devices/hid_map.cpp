#include "devices/hid_map.h"

#include <algorithm>
#include <cmath>

#include "devices/config_fields.h"
#include "scene/error.h"

namespace microsim {

namespace {

int fieldBytes(FieldType t) noexcept {
  switch (t) {
    case FieldType::kInt8: case FieldType::kUint8: return 1;
    case FieldType::kInt16: case FieldType::kUint16: return 2;
    case FieldType::kInt32: return 4;
  }
  return 1;
}

int64_t readField(const uint8_t* p, FieldType t) noexcept {
  switch (t) {
    case FieldType::kInt8: return int8_t(p[0]);
    case FieldType::kUint8: return p[0];
    case FieldType::kInt16: return int16_t(uint16_t(p[0] | (p[1] << 8)));
    case FieldType::kUint16: return uint16_t(p[0] | (p[1] << 8));
    case FieldType::kInt32: return int32_t(uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24);
  }
  return 0;
}

// The keys of a HID device map (HidMap), its report layouts (HidReportLayout), their
// fields (HidField) and buttons (HidButton).
constexpr std::string_view kHidKeys[]{"name", "backend", "match", "usage_page", "usage", "mode", "rate_mm_s", "max_force_n",
                             "max_stiffness_n_per_mm", "workspace_mm", "reports", "output", "timeout_ms", "calibration"};
constexpr std::string_view kMatchKeys[]{"vendor_id", "product_id"};
constexpr std::string_view kReportKeys[]{"id", "length", "axes", "buttons"};
constexpr std::string_view kOutputKeys[]{"id", "length", "force"};
constexpr std::string_view kAxisKeys[]{"axis", "offset", "type", "scale"};
constexpr std::string_view kButtonKeys[]{"button", "offset", "bit"};

FieldType fieldType(const cfg::Object& f) {
  const std::string t = f.choice("type", {"int8", "uint8", "int16", "uint16", "int32"}, "");
  if (t == "int8") return FieldType::kInt8;
  if (t == "uint8") return FieldType::kUint8;
  if (t == "int16") return FieldType::kInt16;
  if (t == "uint16") return FieldType::kUint16;
  if (t == "int32") return FieldType::kInt32;
  f.fail("type", "required: int8, uint8, int16, uint16 or int32");
}

HidReportLayout layout(const cfg::Object& r, bool output) {
  HidReportLayout l;
  l.id = uint8_t(r.integer("id", 0, 255, 0));
  l.length = int(r.integer("length", 1, 1024, -1));
  if (l.length < 1) r.fail("length", "required (bytes, including the report id)");
  const char* axes_key = output ? "force" : "axes";
  if (r.has(axes_key)) {
    const cfg::Json& axes = r.array(axes_key, 0, "an array");
    for (size_t i = 0; i < axes.size(); ++i) {
      const cfg::Object f = r.element(axes_key, i, kAxisKeys);
      static constexpr std::string_view kAxes[]{"x", "y", "z", "rx", "ry", "rz"};
      const std::string name = f.choice("axis", kAxes, "");
      if (name.empty()) f.fail("axis", "required: x, y, z, rx, ry or rz");
      HidField h;
      h.axis = int(std::find(std::begin(kAxes), std::end(kAxes), std::string_view(name)) - std::begin(kAxes));
      if (output && h.axis > 2) f.fail("axis", "force has only x, y, z");
      h.offset = int(f.integer("offset", 0, 1023, -1));
      if (h.offset < 0) f.fail("offset", "required");
      h.type = fieldType(f);
      h.scale = f.number("scale", -1e9, 1e9, 1.0);
      if (h.offset + fieldBytes(h.type) > l.length) f.fail("offset", "field runs past the report's length");
      l.axes.push_back(h);
    }
  }
  if (!output && r.has("buttons")) {
    const cfg::Json& buttons = r.array("buttons", 0, "an array");
    for (size_t i = 0; i < buttons.size(); ++i) {
      const cfg::Object b = r.element("buttons", i, kButtonKeys);
      HidButton h;
      h.offset = int(b.integer("offset", 0, 1023, -1));
      h.bit = int(b.integer("bit", 0, 7, 0));
      if (h.offset < 0 || h.offset >= l.length) b.fail("offset", "required, inside the report");
      const std::string name = b.choice("button", {"cut", "clutch", "irrigate"}, "");
      if (name.empty()) b.fail("button", "required: cut, clutch or irrigate");
      h.button = name == "cut" ? kButtonCut : name == "clutch" ? kButtonClutch : kButtonIrrigate;
      l.buttons.push_back(h);
    }
  }
  return l;
}

}  // namespace

HidMap HidMap::parse(std::string_view text, const std::string& source) {
  const cfg::Json j = cfg::parseObjectText(text, source);
  const cfg::Object p(j, source, "", kHidKeys);
  HidMap m;
  m.name = p.text("name", m.name);
  p.choice("backend", {"hid"}, "hid");
  const cfg::Json& match = p.array("match", 1, "[{vendor_id, product_id}, ...]");
  for (size_t i = 0; i < match.size(); ++i) {
    const cfg::Object e = p.element("match", i, kMatchKeys);
    m.match.push_back({cfg::deviceId(e, "vendor_id"), cfg::deviceId(e, "product_id")});
  }
  m.usage_page = int(p.integer("usage_page", 0, 0xffff, -1));
  m.usage = int(p.integer("usage", 0, 0xffff, -1));
  m.rate_mode = p.choice("mode", {"position", "rate"}, "position") == "rate";
  m.rate_mm_s = p.number("rate_mm_s", 0, 1e5, m.rate_mm_s);
  m.max_force_n = p.number("max_force_n", 0, 100, 0);
  m.max_stiffness_n_per_mm = p.number("max_stiffness_n_per_mm", 0, 100, m.max_force_n > 0 ? 1.0 : 0.0);
  m.timeout_ms = p.number("timeout_ms", 0, 1000, 0.0);
  cfg::workspace(p, m.workspace_min_mm, m.workspace_max_mm);
  m.calibration = parseCalibration(p);
  const cfg::Json& reports = p.array("reports", 1, "a non-empty array");
  for (size_t i = 0; i < reports.size(); ++i) {
    HidReportLayout l = layout(p.element("reports", i, kReportKeys), false);
    const std::string at = "reports[" + std::to_string(i) + "].id";
    for (const HidReportLayout& o : m.reports)
      if (o.id == l.id) throw InputError(source, "field '" + at + "': two layouts for report " + std::to_string(l.id));
    if ((l.id == 0) != (m.reports.empty() || m.reports.front().id == 0) && !m.reports.empty())
      throw InputError(source, "field '" + at + "': mixes reports with and without ids");
    m.reports.push_back(std::move(l));
  }
  if (p.has("output")) {
    m.output = layout(p.child("output", kOutputKeys), true);
    m.has_output = true;
  }
  return m;
}

HidMap HidMap::load(const std::string& path) { return parse(cfg::readTextFile(path, "device config"), path); }

bool HidMap::matches(uint16_t vid, uint16_t pid, int page, int use) const noexcept {
  if (usage_page >= 0 && page >= 0 && page != usage_page) return false;
  if (usage >= 0 && use >= 0 && use != usage) return false;
  for (const HidMatch& m : match)
    if (m.vendor_id == vid && m.product_id == pid) return true;
  return false;
}

int HidMap::longestReport() const noexcept {
  int n = 0;
  for (const HidReportLayout& r : reports) n = std::max(n, r.length);
  return n;
}

IoStatus decodeHidReport(const HidMap& map, std::span<const uint8_t> report, HidInput& in) noexcept {
  if (report.empty()) return IoStatus::kMalformed;
  const HidReportLayout* l = nullptr;
  for (const HidReportLayout& r : map.reports)
    if (r.id == 0 || r.id == report[0]) {
      l = &r;
      break;
    }
  if (!l || report.size() < size_t(l->length)) return IoStatus::kMalformed;
  for (const HidField& f : l->axes) {
    in.axes[size_t(f.axis)] = double(readField(report.data() + f.offset, f.type)) * f.scale;
    in.seen[size_t(f.axis)] = true;
  }
  if (!l->buttons.empty()) {
    uint32_t b = 0;
    for (const HidButton& h : l->buttons)
      if (report[size_t(h.offset)] & (1u << h.bit)) b |= h.button;
    in.buttons = b;
    in.buttons_seen = true;
  }
  return IoStatus::kOk;
}

size_t encodeHidForce(const HidMap& map, glm::dvec3 force_n, std::span<uint8_t> out) noexcept {
  if (!map.has_output || out.size() < size_t(map.output.length)) return 0;
  std::fill(out.begin(), out.begin() + map.output.length, uint8_t(0));
  if (map.output.id != 0) out[0] = map.output.id;
  for (const HidField& f : map.output.axes) {
    const double v = std::round(force_n[f.axis] * f.scale);
    uint8_t* p = out.data() + f.offset;
    const int bytes = fieldBytes(f.type);
    int64_t lo = 0, hi = 0;
    switch (f.type) {
      case FieldType::kInt8: lo = -128; hi = 127; break;
      case FieldType::kUint8: lo = 0; hi = 255; break;
      case FieldType::kInt16: lo = -32768; hi = 32767; break;
      case FieldType::kUint16: lo = 0; hi = 65535; break;
      case FieldType::kInt32: lo = INT32_MIN; hi = INT32_MAX; break;
    }
    const int64_t c = std::isfinite(v) ? std::clamp<int64_t>(int64_t(std::clamp(v, -3e9, 3e9)), lo, hi) : 0;
    for (int k = 0; k < bytes; ++k) p[k] = uint8_t((uint64_t(c) >> (8 * k)) & 0xff);
  }
  return size_t(map.output.length);
}

}  // namespace microsim

#include "devices/hid_map.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <sstream>

#include "devices/config_fields.h"
#include "scene/error.h"

namespace microsim {
using nlohmann::json;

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

struct P : cfg::Fields {
  FieldType type(const json& o, const std::string& at) const {
    const std::string t = o.contains("type") && o["type"].is_string() ? o["type"].get<std::string>() : "";
    if (t == "int8") return FieldType::kInt8;
    if (t == "uint8") return FieldType::kUint8;
    if (t == "int16") return FieldType::kInt16;
    if (t == "uint16") return FieldType::kUint16;
    if (t == "int32") return FieldType::kInt32;
    fail(at + "type", "expected int8, uint8, int16, uint16 or int32");
  }
  int axis(const json& o, const std::string& at) const {
    static const char* names[6] = {"x", "y", "z", "rx", "ry", "rz"};
    if (o.contains("axis") && o["axis"].is_string())
      for (int i = 0; i < 6; ++i)
        if (o["axis"] == names[i]) return i;
    fail(at + "axis", "expected x, y, z, rx, ry or rz");
  }
  HidReportLayout layout(const json& r, const std::string& at, bool output) const {
    if (!r.is_object()) fail(at, "expected an object");
    HidReportLayout l;
    l.id = uint8_t(num(r, "id", at + ".", 0, 255, 0));
    l.length = int(num(r, "length", at + ".", 1, 1024, -1));
    if (l.length < 1) fail(at + ".length", "required (bytes, including the report id)");
    const char* axes_key = output ? "force" : "axes";
    if (r.contains(axes_key)) {
      if (!r[axes_key].is_array()) fail(at + "." + axes_key, "expected an array");
      for (size_t i = 0; i < r[axes_key].size(); ++i) {
        const json& f = r[axes_key][i];
        const std::string fa = at + "." + axes_key + "[" + std::to_string(i) + "].";
        if (!f.is_object()) fail(fa, "expected an object");
        HidField h;
        h.axis = axis(f, fa);
        if (output && h.axis > 2) fail(fa + "axis", "force has only x, y, z");
        h.offset = int(num(f, "offset", fa, 0, 1023, -1));
        if (h.offset < 0) fail(fa + "offset", "required");
        h.type = type(f, fa);
        h.scale = num(f, "scale", fa, -1e9, 1e9, 1.0);
        if (h.offset + fieldBytes(h.type) > l.length) fail(fa + "offset", "field runs past the report's length");
        l.axes.push_back(h);
      }
    }
    if (!output && r.contains("buttons")) {
      if (!r["buttons"].is_array()) fail(at + ".buttons", "expected an array");
      for (size_t i = 0; i < r["buttons"].size(); ++i) {
        const json& b = r["buttons"][i];
        const std::string ba = at + ".buttons[" + std::to_string(i) + "].";
        if (!b.is_object()) fail(ba, "expected an object");
        HidButton h;
        h.offset = int(num(b, "offset", ba, 0, 1023, -1));
        h.bit = int(num(b, "bit", ba, 0, 7, 0));
        if (h.offset < 0 || h.offset >= l.length) fail(ba + "offset", "required, inside the report");
        const std::string name = b.contains("button") && b["button"].is_string() ? b["button"].get<std::string>() : "";
        if (name == "cut") h.button = kButtonCut;
        else if (name == "clutch") h.button = kButtonClutch;
        else fail(ba + "button", "expected cut or clutch");
        l.buttons.push_back(h);
      }
    }
    return l;
  }
};

}  // namespace

HidMap HidMap::parse(std::string_view text, const std::string& source) {
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw InputError(source, "not a JSON object");
  const P p{{source}};
  HidMap m;
  if (j.contains("name") && j["name"].is_string()) m.name = j["name"].get<std::string>();
  if (j.contains("backend") && j["backend"] != "hid") p.fail("backend", "expected \"hid\"");
  if (!j.contains("match") || !j["match"].is_array() || j["match"].empty()) p.fail("match", "expected [{vendor_id, product_id}, ...]");
  for (size_t i = 0; i < j["match"].size(); ++i) {
    const json& e = j["match"][i];
    const std::string at = "match[" + std::to_string(i) + "].";
    if (!e.is_object()) p.fail(at, "expected an object");
    m.match.push_back({p.id(e, "vendor_id", at), p.id(e, "product_id", at)});
  }
  m.usage_page = int(p.num(j, "usage_page", "", 0, 0xffff, -1));
  m.usage = int(p.num(j, "usage", "", 0, 0xffff, -1));
  if (j.contains("mode")) {
    if (j["mode"] == "rate") m.rate_mode = true;
    else if (j["mode"] != "position") p.fail("mode", "expected rate or position");
  }
  m.rate_mm_s = p.num(j, "rate_mm_s", "", 0, 1e5, m.rate_mm_s);
  m.max_force_n = p.num(j, "max_force_n", "", 0, 100, 0);
  m.max_stiffness_n_per_mm = p.num(j, "max_stiffness_n_per_mm", "", 0, 100, m.max_force_n > 0 ? 1.0 : 0.0);
  p.workspace(j, m.workspace_min_mm, m.workspace_max_mm);
  if (!j.contains("reports") || !j["reports"].is_array() || j["reports"].empty()) p.fail("reports", "expected a non-empty array");
  for (size_t i = 0; i < j["reports"].size(); ++i) {
    HidReportLayout l = p.layout(j["reports"][i], "reports[" + std::to_string(i) + "]", false);
    for (const HidReportLayout& o : m.reports)
      if (o.id == l.id) p.fail("reports[" + std::to_string(i) + "].id", "two layouts for report " + std::to_string(l.id));
    if ((l.id == 0) != (m.reports.empty() || m.reports.front().id == 0) && !m.reports.empty())
      p.fail("reports[" + std::to_string(i) + "].id", "mixes reports with and without ids");
    m.reports.push_back(std::move(l));
  }
  if (j.contains("output")) {
    m.output = p.layout(j["output"], "output", true);
    m.has_output = true;
  }
  return m;
}

HidMap HidMap::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open device config");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), path);
}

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

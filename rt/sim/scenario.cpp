#include "rt/sim/scenario.h"

#include <filesystem>
#include <optional>

#include "scene/config_reader.h"
#include "scene/error.h"
#include "scene/input_limits.h"

namespace microsim {
namespace fs = std::filesystem;

namespace {

// The keys of a scenario file (Scenario), and of its parts: encoding (LloParams), the
// tool, each variant, and a view (ViewSpec).
constexpr std::string_view kScenarioKeys[]{"name",        "tissues",      "tf",            "microscope_tf", "encode",
                                           "tool",        "spare_nodes",  "spare_bricks",  "atlas_borders", "classification", "variants", "texture_budget_mb",
                                           "blackbox_seconds", "gpio", "scoring", "display", "tools", "instruments",
                                           "min_island_voxels", "audio", "bleeding"};
constexpr std::string_view kBleedingKeys[]{"enabled",  "gravity",  "step_hz",         "irrigation_ml_per_s",
                                           "reach_mm", "merge_mm", "vessel_radius_mm"};
constexpr std::string_view kAudioKeys[]{"volume", "proximity_tone", "proximity_hz", "force_tone", "force_hz"};
constexpr std::string_view kDisplayKeys[]{"layout",          "stereo",          "eye_width",          "eye_height",
                                          "console_width",   "console_height",  "microscope_monitor", "console_monitor",
                                          "microscope_fullscreen", "console_fullscreen", "convergence_mm", "warn_distance_mm",
                                          "frame_rate_hz"};
constexpr std::string_view kScoringKeys[]{"window_s",           "harm_ratio_ref",      "critical_weight", "efficiency_share",
                                          "healthy_budget_mm3", "over_limit_budget_s", "contact_budget",  "efficiency_ref_mm3_per_mm",
                                          "blood_harm_mm3_per_ml"};
constexpr std::string_view kEncodeKeys[]{"min_edge", "variance", "threshold"};
constexpr std::string_view kToolKeys[]{"kind", "radius_mm", "shaft_radius_mm", "shaft_length_mm", "burr"};
constexpr std::string_view kVariantKeys[]{"volume",       "labels",     "brain_mask", "tumour",
                                          "vessel",       "probe_script", "microscope", "supervisor"};
constexpr std::string_view kVesselKeys[]{"path_mm", "radius_mm", "intensity"};
constexpr std::string_view kViewKeys[]{"target_mm", "azimuth_deg", "elevation_deg", "distance_mm", "fov_deg",
                                       "width",     "height",      "stereo_base_mm"};

constexpr std::string_view kGpioKeys[]{"footswitch", "clutch",   "tick",      "fault",          "zoom_in",
                                       "zoom_out",   "focus_in", "focus_out", "debounce_ticks", "irrigate"};
constexpr std::string_view kGpioLineKeys[]{"chip", "offset", "name", "active_low"};

std::optional<GpioLineSpec> readGpioLine(const cfg::Object& gpio, std::string_view role) {
  if (!gpio.has(role)) return std::nullopt;
  const cfg::Object o = gpio.child(role, kGpioLineKeys);
  GpioLineSpec l;
  l.chip = o.requiredText("chip");
  if (l.chip.empty()) o.fail("chip", "required: gpiochipN, a /dev/gpiochipN path or a chip label");
  l.offset = int(o.integer("offset", 0, 1023, -1));
  l.name = o.text("name", "");
  if ((l.offset < 0) == l.name.empty()) o.fail(l.name.empty() ? "offset" : "name", "give the line's offset or its name, one of them");
  l.active_low = o.flag("active_low", false);
  return l;
}

// Where a scenario's paths resolve, and for a recorded one the folders they must stay in.
struct PathBase {
  std::string dir;
  const std::vector<std::string>* confine = nullptr;
};

std::string resolvePath(const std::string& s, const PathBase& base, const cfg::Object& o, std::string_view key) {
  if (s.empty() || s.rfind("phantom:", 0) == 0) return s;
  const std::string resolved = fs::path(s).is_absolute() ? s : (fs::path(base.dir) / s).lexically_normal().string();
  if (!base.confine || base.confine->empty()) return resolved;
  const std::vector<std::string> rest(base.confine->begin() + 1, base.confine->end());
  return resolveInsidePath(resolved, base.confine->front(), o.source(), o.field(key), rest);
}

ViewSpec readView(const cfg::Object& o) {
  ViewSpec v;
  if (o.has("target_mm")) {
    v.target_mm = o.vec3("target_mm", -1e5, 1e5);
    v.has_target = true;
  }
  v.azimuth_deg = o.number("azimuth_deg", -360, 360, v.azimuth_deg);
  v.elevation_deg = o.number("elevation_deg", -90, 90, v.elevation_deg);
  v.distance_mm = o.number("distance_mm", 0, 1e4, v.distance_mm);
  v.fov_deg = o.number("fov_deg", 1, 170, v.fov_deg);
  v.width = int(o.integer("width", 16, 4096, v.width));
  v.height = int(o.integer("height", 16, 4096, v.height));
  v.stereo_base_mm = o.number("stereo_base_mm", 0, 100, v.stereo_base_mm);
  return v;
}

bool available(const std::string& volume) {
  std::error_code ec;
  return volume.rfind("phantom:", 0) == 0 || fs::exists(volume, ec);
}

// One variant's fields, checked whether or not its volume is present, so that a typo
// in the ch2 variant is caught on a machine without mricron-data too.
struct Variant {
  std::string volume, labels, brain_mask, probe_script;
  std::optional<TumourSpec> tumour;
  std::optional<VesselSpec> vessel;
  ViewSpec microscope, supervisor;
};

VesselSpec readVessel(const cfg::Object& o) {
  VesselSpec s;
  const cfg::Json& path = o.array("path_mm", 2, "at least two points [x, y, z]");
  for (size_t i = 0; i < path.size(); ++i) {
    const cfg::Json& p = path[i];
    if (!p.is_array() || p.size() != 3 || !p[0].is_number() || !p[1].is_number() || !p[2].is_number())
      throw InputError(o.source(), "field '" + o.field("path_mm") + "[" + std::to_string(i) + "]': expected [x, y, z] in mm");
    s.path_mm.emplace_back(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
  }
  s.radius_mm = o.number("radius_mm", 0.2, 10.0, s.radius_mm);
  s.intensity = uint8_t(o.integer("intensity", 0, 255, s.intensity));
  return s;
}

Variant readVariant(const cfg::Object& v, const PathBase& base) {
  Variant r;
  r.volume = resolvePath(v.requiredText("volume"), base, v, "volume");
  if (r.volume.empty()) v.fail("volume", "required");
  r.labels = resolvePath(v.text("labels", ""), base, v, "labels");
  r.brain_mask = resolvePath(v.text("brain_mask", ""), base, v, "brain_mask");
  if (v.has("tumour")) {
    const std::vector<double> t = v.numbers("tumour", 4, -1e5, 1e5, "[x, y, z, radius_mm]");
    TumourSpec ts;
    ts.centre_mm = glm::dvec3(t[0], t[1], t[2]);
    ts.radius_mm = t[3];
    if (!(ts.radius_mm > 0.0)) v.fail("tumour", "radius must be positive");
    r.tumour = ts;
  }
  if (v.has("vessel")) {
    if (r.labels.empty() && r.brain_mask.empty() && r.volume.rfind("phantom:", 0) != 0)
      v.fail("vessel", "needs labels or a brain_mask: the vessel runs through labelled brain");
    r.vessel = readVessel(v.child("vessel", kVesselKeys));
  }
  r.probe_script = resolvePath(v.requiredText("probe_script"), base, v, "probe_script");
  if (r.probe_script.empty()) v.fail("probe_script", "required");
  if (v.has("microscope")) r.microscope = readView(v.child("microscope", kViewKeys));
  if (v.has("supervisor")) r.supervisor = readView(v.child("supervisor", kViewKeys));
  return r;
}

// Each section of the scenario's top level into s (parseScenario calls them in order).
void readEncodeScoring(const cfg::Object& top, Scenario& s) {
  if (top.has("encode")) {
    const cfg::Object e = top.child("encode", kEncodeKeys);
    s.encode.min_edge = int(e.integer("min_edge", 1, 64, 8));
    s.encode.variance = e.number("variance", 0, 1e6, 0);
    s.encode.threshold = int(e.integer("threshold", -1, 255, 0));
  }
  if (top.has("scoring")) {
    const cfg::Object o = top.child("scoring", kScoringKeys);
    ScoringConfig& c = s.scoring;
    c.window_s = o.number("window_s", 0.5, 600, c.window_s);
    c.harm_ratio_ref = o.number("harm_ratio_ref", 0.001, 1000, c.harm_ratio_ref);
    c.critical_weight = o.number("critical_weight", 1, 1000, c.critical_weight);
    c.blood_harm_mm3_per_ml = o.number("blood_harm_mm3_per_ml", 0, 1e6, c.blood_harm_mm3_per_ml);
    c.efficiency_share = o.number("efficiency_share", 0, 1, c.efficiency_share);
    c.healthy_budget_mm3 = o.number("healthy_budget_mm3", 0, 1e7, c.healthy_budget_mm3);
    c.over_limit_budget_s = o.number("over_limit_budget_s", 0, 1e5, c.over_limit_budget_s);
    c.contact_budget = o.number("contact_budget", 0, 1e6, c.contact_budget);
    c.efficiency_ref_mm3_per_mm = o.number("efficiency_ref_mm3_per_mm", 0, 1e5, c.efficiency_ref_mm3_per_mm);
  }
}

void readDisplayAudioGpio(const cfg::Object& top, Scenario& s) {
  if (top.has("display")) {
    const cfg::Object d = top.child("display", kDisplayKeys);
    DisplayConfig& c = s.display;
    if (d.has("layout")) c.single_window = d.choice("layout", {"dual", "single"}, "") == "single";
    if (d.has("stereo")) c.stereo = parseStereoMode(d.choice("stereo", {"sbs", "anaglyph", "quad", "mono"}, ""), "stereo");
    c.eye.x = int(d.integer("eye_width", 16, 8192, c.eye.x));
    c.eye.y = int(d.integer("eye_height", 16, 8192, c.eye.y));
    c.console.x = int(d.integer("console_width", 320, 8192, c.console.x));
    c.console.y = int(d.integer("console_height", 240, 8192, c.console.y));
    c.microscope_monitor = int(d.integer("microscope_monitor", 0, 15, -1));
    c.console_monitor = int(d.integer("console_monitor", 0, 15, -1));
    c.microscope_fullscreen = d.flag("microscope_fullscreen", false);
    c.console_fullscreen = d.flag("console_fullscreen", false);
    s.convergence_mm = d.number("convergence_mm", 0, 2000, s.convergence_mm);
    s.warn_distance_mm = d.number("warn_distance_mm", 0, 100, s.warn_distance_mm);
    s.frame_rate_hz = d.number("frame_rate_hz", 10, 240, s.frame_rate_hz);
  }
  if (top.has("audio")) {
    const cfg::Object a = top.child("audio", kAudioKeys);
    s.audio.volume = a.number("volume", 0, 1, s.audio.volume);
    s.audio.proximity_tone = a.flag("proximity_tone", s.audio.proximity_tone);
    s.audio.proximity_hz = a.number("proximity_hz", 100, 8000, s.audio.proximity_hz);
    s.audio.force_tone = a.flag("force_tone", s.audio.force_tone);
    s.audio.force_hz = a.number("force_hz", 100, 8000, s.audio.force_hz);
  }
  if (top.has("gpio")) {
    const cfg::Object g = top.child("gpio", kGpioKeys);
    s.gpio.footswitch = readGpioLine(g, "footswitch");
    s.gpio.clutch = readGpioLine(g, "clutch");
    s.gpio.tick = readGpioLine(g, "tick");
    s.gpio.fault = readGpioLine(g, "fault");
    s.gpio.irrigate = readGpioLine(g, "irrigate");
    s.gpio.zoom_in = readGpioLine(g, "zoom_in");
    s.gpio.zoom_out = readGpioLine(g, "zoom_out");
    s.gpio.focus_in = readGpioLine(g, "focus_in");
    s.gpio.focus_out = readGpioLine(g, "focus_out");
    s.gpio.debounce_ticks = int(g.integer("debounce_ticks", 1, 1000, s.gpio.debounce_ticks));
  }
}

// One tool of the scenario's tray, as the instrument table's type named by its "kind".
ToolSpec readTool(const cfg::Object& t, const InstrumentTable& table) {
  const std::string name = t.requiredText("kind");
  const InstrumentType* type = table.find(name);
  if (!type) t.fail("kind", "no instrument \"" + name + "\" on the tray (" + table.names() + ")");
  ToolSpec spec;
  spec.name = type->name;
  spec.kind = instrumentKindFromName(type->look);
  spec.spec = type->spec;
  spec.spec.tip_radius_mm = t.number("radius_mm", type->min_radius_mm, type->max_radius_mm, type->spec.tip_radius_mm);
  spec.spec.shaft_radius_mm = t.number("shaft_radius_mm", 0.1, 50, type->spec.shaft_radius_mm);
  spec.spec.shaft_length_mm = t.number("shaft_length_mm", 5, 500, type->spec.shaft_length_mm);
  if (t.has("burr")) {
    if (type->burrs.empty()) t.fail("burr", "only a drill takes a burr");
    std::vector<std::string_view> names;
    for (const auto& b : type->burrs) names.push_back(b.name);
    const std::string burr = t.choice("burr", cfg::Keys(names), "");
    for (const auto& b : type->burrs)
      if (b.name == burr) {
        spec.spec.wear_coefficient = b.wear_coefficient;
        spec.spec.vibration_scale = b.vibration_scale;
      }
  }
  spec.radius_mm = spec.spec.tip_radius_mm;
  spec.shaft_radius_mm = spec.spec.shaft_radius_mm;
  spec.shaft_length_mm = spec.spec.shaft_length_mm;
  return spec;
}

// The operating field: what the scenario says, the vessel's lumen from the vessel it draws.
void readBleeding(const cfg::Object& top, const Variant& chosen, Scenario& s) {
  FieldConfig& f = s.bleeding;
  if (chosen.vessel) f.vessel_radius_mm = chosen.vessel->radius_mm;
  if (top.has("bleeding")) {
    const cfg::Object b = top.child("bleeding", kBleedingKeys);
    f.enabled = b.flag("enabled", f.enabled);
    if (b.has("gravity")) {
      const glm::dvec3 g = b.vec3("gravity", -1.0, 1.0);
      if (!(glm::length(g) > 0.1)) b.fail("gravity", "a direction is needed: [x, y, z], not all zero");
      f.gravity = glm::normalize(g);
    }
    const double hz = b.number("step_hz", 30.0, 1000.0, 50.0);
    f.step_ticks = std::max(1, int(std::lround(1000.0 / hz)));
    f.irrigation_ml_per_s = b.number("irrigation_ml_per_s", 0.0, 100.0, f.irrigation_ml_per_s);
    f.reach_mm = b.number("reach_mm", 0.0, 20.0, f.reach_mm);
    f.merge_mm = b.number("merge_mm", 0.0, 100.0, f.merge_mm);
    f.vessel_radius_mm = b.number("vessel_radius_mm", 0.05, 20.0, f.vessel_radius_mm);
  }
  for (size_t i = 0; i < s.tools.size() && i < f.tools.size(); ++i)  // what each tool does to blood
    f.tools[i] = {s.tools[i].spec.tip_radius_mm, s.tools[i].spec.blood_suction_ml_per_s, s.tools[i].spec.coagulate_s};
}

}  // namespace

Scenario loadScenario(const std::string& path) {
  // Every path inside a file resolves against that file's own folder.
  const std::string base = fs::path(path).parent_path().string();
  Scenario s = parseScenario(cfg::readTextFile(path, "scenario"), path, base.empty() ? "." : base);
  // Each file the chosen variant needs, named with the key that gave it and where it led.
  const std::pair<const char*, const std::string*> files[] = {
      {"tissues", &s.tissues},     {"tf", &s.tf},          {"microscope_tf", &s.microscope_tf}, {"instruments", &s.instruments},
      {"probe_script", &s.probe_script}, {"volume", &s.volume}, {"labels", &s.source.labels},   {"brain_mask", &s.source.brain_mask}};
  for (const auto& [key, file] : files) {
    std::error_code ec;
    if (file->empty() || file->rfind("phantom:", 0) == 0 || fs::exists(*file, ec)) continue;
    throw InputError(path, std::string("field '") + key + "': " + *file + " does not exist (paths in a scenario resolve against its own folder, " +
                               fs::absolute(base.empty() ? "." : base).lexically_normal().string() + ")");
  }
  return s;
}

Scenario parseScenario(std::string_view text, const std::string& path, const std::string& base_dir,
                       const InstrumentTable* instruments, const std::vector<std::string>* confine) {
  const cfg::Json j = cfg::parseObjectText(text, path);
  const cfg::Object top(j, path, "", kScenarioKeys);
  const PathBase base{base_dir, confine};
  Scenario s;
  s.file = path;
  s.name = top.text("name", "");
  s.tissues = resolvePath(top.text("tissues", ""), base, top, "tissues");
  s.tf = resolvePath(top.text("tf", ""), base, top, "tf");
  s.microscope_tf = resolvePath(top.text("microscope_tf", ""), base, top, "microscope_tf");
  s.spare_nodes = size_t(top.integer("spare_nodes", 0, 10000000, int64_t(s.spare_nodes)));
  s.min_island_voxels = size_t(top.integer("min_island_voxels", 0, 1000000, int64_t(s.min_island_voxels)));
  s.spare_bricks = size_t(top.integer("spare_bricks", 0, 10000000, int64_t(s.spare_bricks)));
  s.blackbox_seconds = top.number("blackbox_seconds", 0.1, 600, s.blackbox_seconds);
  readEncodeScoring(top, s);
  readDisplayAudioGpio(top, s);
  if (top.has("atlas_borders")) s.atlas_borders = *atlasBordersNamed(top.choice("atlas_borders", {"copied", "none"}, ""));
  s.texture_budget_mb = top.number("texture_budget_mb", 1, 1048576, s.texture_budget_mb);
  if (top.has("classification"))
    s.classification = top.choice("classification", {"pre", "post"}, "") == "post" ? Classification::kPost : Classification::kPre;
  InstrumentTable own_table;
  if (top.has("instruments") && !instruments) {
    s.instruments = resolvePath(top.requiredText("instruments"), base, top, "instruments");
    own_table = InstrumentTable::load(s.instruments);
  }
  const InstrumentTable& table = instruments ? *instruments : own_table;
  s.instruments_json = table.json();
  const auto readToolOf = [&](const cfg::Object& t) { return readTool(t, table); };
  // Without a "tool" the trainee holds the probe, a blunt dissector that removes nothing.
  static constexpr std::string_view kProbeOnly = R"({"kind": "probe"})";
  const cfg::Json probe_only = cfg::Json::parse(kProbeOnly);
  const ToolSpec first = readToolOf(top.has("tool") ? top.child("tool", kToolKeys) : cfg::Object(probe_only, path, "tool", kToolKeys));
  s.tool = first.kind;
  s.tool_radius_mm = first.radius_mm;
  s.tool_shaft_radius_mm = first.shaft_radius_mm;
  s.tool_shaft_length_mm = first.shaft_length_mm;
  s.tools = {first};
  if (top.has("tools")) {
    const cfg::Json& more = top.array("tools", 1, "a non-empty array of tools like \"tool\"");
    if (more.size() + 1 > kMaxTools) top.fail("tools", "at most " + std::to_string(kMaxTools - 1) + " besides \"tool\"");
    for (size_t i = 0; i < more.size(); ++i) s.tools.push_back(readToolOf(top.element("tools", i, kToolKeys)));
  }
  const cfg::Json& variants = top.array("variants", 1, "a non-empty array");
  std::optional<Variant> chosen;
  for (size_t i = 0; i < variants.size(); ++i) {
    Variant v = readVariant(top.element("variants", i, kVariantKeys), base);
    if (!chosen && available(v.volume)) chosen = std::move(v);
  }
  if (!chosen) throw InputError(path, "no variant's volume is available (install mricron-data, or add a phantom variant)");
  s.volume = chosen->volume;
  s.source.labels = chosen->labels;
  s.source.brain_mask = chosen->brain_mask;
  s.source.tumour = chosen->tumour;
  s.source.vessel = chosen->vessel;
  s.source.min_island_voxels = s.min_island_voxels;
  s.probe_script = chosen->probe_script;
  s.microscope = chosen->microscope;
  s.supervisor = chosen->supervisor;
  readBleeding(top, *chosen, s);
  return s;
}

}  // namespace microsim

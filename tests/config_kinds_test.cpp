// Every kind of config file microsim reads: the shipped files load, and a typo'd key in
// a copy of one is refused with its path and the nearest known key.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>

#include "devices/hid_map.h"
#include "devices/sim_probe.h"
#include "devices/usb_config.h"
#include "render/transfer_function.h"
#include "rt/sim/scenario.h"
#include "scene/config_reader.h"
#include "scene/error.h"
#include "scene/raw_reader.h"
#include "scene/instruments/instrument.h"
#include "scene/tissue.h"

namespace microsim {
namespace {
namespace fs = std::filesystem;
using Parse = std::function<void(const std::string& text, const std::string& source)>;

const std::string kConfig = std::string(MICROSIM_SOURCE_DIR) + "/config";

std::string shipped(const std::string& relative) { return cfg::readTextFile(kConfig + "/" + relative, "test input"); }

// Replaces the first `from` in `text` (which must hold it) by `to`.
std::string edit(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

std::string errorOf(const Parse& parse, const std::string& text) {
  try {
    parse(text, "typo.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}

void expectTypoNamed(const Parse& parse, const std::string& text, const std::string& path, const std::string& nearest) {
  const std::string e = errorOf(parse, text);
  EXPECT_NE(e.find("typo.json: field '" + path + "': unknown key; did you mean '" + nearest + "'?"), std::string::npos) << e;
}

const Parse kScenario = [](const std::string& t, const std::string& s) { (void)parseScenario(t, s, kConfig + "/scenarios"); };
const Parse kTf = [](const std::string& t, const std::string& s) { (void)TransferFunction::parse(t, s); };
const Parse kTissues = [](const std::string& t, const std::string& s) { (void)TissueTable::parse(t, s); };
const Parse kProbe = [](const std::string& t, const std::string& s) { (void)ProbeScript::parse(t, s); };
const Parse kHid = [](const std::string& t, const std::string& s) { (void)HidMap::parse(t, s); };
const Parse kUsb = [](const std::string& t, const std::string& s) { (void)UsbProbeConfig::parse(t, s, kConfig + "/devices"); };
const Parse kRaw = [](const std::string& t, const std::string& s) { (void)parseRawSidecar(t, s, "."); };

TEST(ConfigKinds, ScenarioTyposAreRefused) {
  const std::string text = shipped("scenarios/phantom.json");
  EXPECT_EQ(errorOf(kScenario, text), "accepted");
  expectTypoNamed(kScenario, edit(text, "\"spare_bricks\"", "\"spare_brickz\""), "spare_brickz", "spare_bricks");
  expectTypoNamed(kScenario, edit(text, "\"radius_mm\"", "\"radius_mn\""), "tool.radius_mn", "radius_mm");
  expectTypoNamed(kScenario, edit(text, "\"fov_deg\"", "\"fov_dg\""), "variants[0].microscope.fov_dg", "fov_deg");
  // A variant whose volume is absent is checked too: the ch2 variant on a machine
  // without mricron-data.
  const std::string ch2 = shipped("scenarios/craniotomy.json");
  const std::string absent = edit(ch2, "/usr/share/mricron/templates/ch2.nii.gz", "/nonexistent/ch2.nii.gz");
  EXPECT_EQ(errorOf(kScenario, absent), "accepted");
  expectTypoNamed(kScenario, edit(absent, "\"brain_mask\"", "\"brain_msk\""), "variants[0].brain_msk", "brain_mask");
}

TEST(ConfigKinds, TransferFunctionTyposAreRefused) {
  const std::string text = shipped("tf/opaque.json");
  EXPECT_EQ(errorOf(kTf, text), "accepted");
  expectTypoNamed(kTf, edit(text, "\"color\": [1.0, 0.78, 0.65]", "\"color\": [1.0, 0.78, 0.65], \"opacty\": 0.2"),
                  "labels.1.opacty", "opacity");
  expectTypoNamed(kTf, edit(text, "\"reference_step_mm\"", "\"reference_step\""), "reference_step", "reference_step_mm");
}

const Parse kInstruments = [](const std::string& t, const std::string& s) { (void)InstrumentTable::parse(t, s); };

TEST(ConfigKinds, InstrumentTableTyposAreRefused) {
  const std::string text = shipped("instruments.json");
  EXPECT_EQ(errorOf(kInstruments, text), "accepted");
  expectTypoNamed(kInstruments, edit(text, "\"stall_force_n\"", "\"stall_forec_n\""), "instruments.drill.stall_forec_n",
                  "stall_force_n");
  // A drill-only key on the aspirator, and a law that does not exist.
  EXPECT_NE(errorOf(kInstruments, edit(text, "\"suction\": 0.8", "\"suction\": 0.8, \"rpm\": 1000")).find("instruments.aspirator.rpm"),
            std::string::npos);
  EXPECT_NE(errorOf(kInstruments, edit(text, "\"law\": \"none\"", "\"law\": \"cauterise\"")).find("law"), std::string::npos);
  // Only forceps grasp.
  EXPECT_NE(errorOf(kInstruments, edit(text, "\"suction\": 0.8", "\"suction\": 0.8, \"grasp_slip_n\": 0.5"))
                .find("field 'instruments.aspirator.grasp_slip_n': only forceps (law \"none\") grasp"),
            std::string::npos);
  // The shipped file is the built-in tray.
  const InstrumentTable built_in, shipped_table = InstrumentTable::parse(text, "instruments.json");
  EXPECT_EQ(built_in.names(), shipped_table.names());
  for (const InstrumentType& t : built_in.types()) {
    const InstrumentType* u = shipped_table.find(t.name);
    ASSERT_NE(u, nullptr);
    EXPECT_EQ(t.spec.tip_radius_mm, u->spec.tip_radius_mm);
    EXPECT_EQ(t.spec.wear_coefficient, u->spec.wear_coefficient);
    EXPECT_EQ(t.spec.stall_force_n, u->spec.stall_force_n);
    EXPECT_EQ(t.spec.suction, u->spec.suction);
    EXPECT_EQ(t.spec.grasp_slip_n, u->spec.grasp_slip_n);
    EXPECT_EQ(t.max_radius_mm, u->max_radius_mm);
  }
}

// The scenario's tools name instruments of the tray, sized within its range.
TEST(ConfigKinds, AScenarioNamesItsInstrumentsAndTheirSizesStrictly) {
  const std::string text = shipped("scenarios/craniotomy.json");
  EXPECT_EQ(errorOf(kScenario, text), "accepted");
  const std::string unknown = errorOf(kScenario, edit(text, "\"kind\": \"drill\"", "\"kind\": \"laser\""));
  EXPECT_NE(unknown.find("field 'tool.kind': no instrument \"laser\" on the tray (aspirator, bipolar, drill, probe)"), std::string::npos)
      << unknown;
  // A 7 mm burr: the tray holds 1-6 mm (radius 0.5-3).
  const std::string big = errorOf(kScenario, edit(text, "\"radius_mm\": 3.0", "\"radius_mm\": 3.5"));
  EXPECT_NE(big.find("field 'tool.radius_mm'"), std::string::npos) << big;
  EXPECT_NE(big.find("0.5..3"), std::string::npos) << big;
  const std::string burr = errorOf(kScenario, edit(text, "\"burr\": \"cutting\"", "\"burr\": \"diamnod\""));
  EXPECT_NE(burr.find("tool.burr"), std::string::npos) << burr;
  EXPECT_NE(errorOf(kScenario, edit(text, "{\"kind\": \"aspirator\", \"radius_mm\": 1.5}", "{\"kind\": \"aspirator\", \"burr\": \"cutting\"}"))
                .find("only a drill takes a burr"),
            std::string::npos);
}

TEST(ConfigKinds, TissueTableTyposAreRefused) {
  const std::string text = shipped("tissues.json");
  EXPECT_EQ(errorOf(kTissues, text), "accepted");
  expectTypoNamed(kTissues, edit(text, "\"stiffness_n_per_mm\"", "\"stiffness_n_per_mn\""), "tissues.0.stiffness_n_per_mn",
                  "stiffness_n_per_mm");
  expectTypoNamed(kTissues, edit(text, "\"hardness_n_per_mm2\"", "\"hardnes_n_per_mm2\""), "tissues.1.hardnes_n_per_mm2",
                  "hardness_n_per_mm2");
  expectTypoNamed(kTissues, edit(text, "\"tissues\"", "\"tissue\""), "tissue", "tissues");
  // Bone does not yield: the drill cuts it.
  EXPECT_NE(errorOf(kTissues, edit(text, "\"rigid\": true", "\"rigid\": true, \"yield_n\": 2"))
                .find("field 'tissues.2.yield_n': rigid tissue never yields"),
            std::string::npos);
  // The shipped file is the built-in table.
  const TissueTable built_in, shipped_table = TissueTable::parse(text, "tissues.json");
  for (int l = 0; l < 7; ++l) {
    EXPECT_EQ(built_in[uint8_t(l)].yield_n, shipped_table[uint8_t(l)].yield_n) << l;
    EXPECT_EQ(built_in[uint8_t(l)].stiffness_n_per_mm, shipped_table[uint8_t(l)].stiffness_n_per_mm) << l;
  }
}

TEST(ConfigKinds, ProbeScriptTyposAreRefused) {
  const std::string text = shipped("probe/craniotomy_phantom.json");
  EXPECT_EQ(errorOf(kProbe, text), "accepted");
  expectTypoNamed(kProbe, edit(text, "\"speed_mm_s\"", "\"speed_mm\""), "waypoints[0].speed_mm", "speed_mm_s");
  expectTypoNamed(kProbe, edit(text, "\"max_force_n\"", "\"max_forse_n\""), "max_forse_n", "max_force_n");
  expectTypoNamed(kProbe, edit(text, "\"waypoints\"", "\"faults\": {\"jiter_mm\": 1}, \"waypoints\""), "faults.jiter_mm",
                  "jitter_mm");
}

TEST(ConfigKinds, HidDeviceMapTyposAreRefused) {
  const std::string text = shipped("devices/spacemouse_classic.json");
  EXPECT_EQ(errorOf(kHid, text), "accepted");
  expectTypoNamed(kHid, edit(text, "\"rate_mm_s\"", "\"rate_mms\""), "rate_mms", "rate_mm_s");
  expectTypoNamed(kHid, edit(text, "\"scale\"", "\"scael\""), "reports[0].axes[0].scael", "scale");
  expectTypoNamed(kHid, edit(text, "\"bit\"", "\"bits\""), "reports[2].buttons[0].bits", "bit");
  expectTypoNamed(kHid, edit(text, "\"product_id\"", "\"prodcut_id\""), "match[0].prodcut_id", "product_id");
}

TEST(ConfigKinds, UsbAndFalconConfigTyposAreRefused) {
  const std::string usb = shipped("devices/microsim_usb_probe.json");
  EXPECT_EQ(errorOf(kUsb, usb), "accepted");
  expectTypoNamed(kUsb, edit(usb, "\"in_flight\"", "\"inflight\""), "inflight", "in_flight");
  const std::string falcon = shipped("devices/novint_falcon.json");
  EXPECT_EQ(errorOf(kUsb, falcon), "accepted");
  expectTypoNamed(kUsb, edit(falcon, "\"timeout_ms\"", "\"geometry\": {\"upper_arm\": 60}, \"timeout_ms\""),
                  "geometry.upper_arm", "upper_arm_mm");
  // The usb backend loads no firmware: the key is refused even when empty.
  EXPECT_NE(errorOf(kUsb, edit(usb, "\"in_flight\"", "\"firmware\": \"\", \"in_flight\"")).find("only the falcon backend"),
            std::string::npos);
}

TEST(ConfigKinds, RawSidecarTyposAreRefused) {
  EXPECT_EQ(errorOf(kRaw, R"({"dims": [2, 2, 2], "spacing_mm": [1, 1, 1]})"), "accepted");
  expectTypoNamed(kRaw, R"({"dims": [2, 2, 2], "spacing": [1, 1, 1]})", "spacing", "spacing_mm");
  expectTypoNamed(kRaw, R"({"dims": [2, 2, 2], "endianness": "big"})", "endianness", "endian");
}

TEST(ConfigKinds, EveryShippedConfigLoads) {
  int files = 0;
  auto each = [&](const std::string& folder, const Parse& parse) {
    for (const auto& e : fs::directory_iterator(kConfig + "/" + folder)) {
      if (e.path().extension() != ".json") continue;
      const std::string path = e.path().string();
      EXPECT_EQ(errorOf(parse, cfg::readTextFile(path, "config")), "accepted") << path;
      ++files;
    }
  };
  each("scenarios", kScenario);
  each("tf", kTf);
  each("probe", kProbe);
  for (const auto& e : fs::directory_iterator(kConfig + "/devices")) {
    const std::string backend = deviceConfigBackend(e.path().string());
    EXPECT_EQ(errorOf(backend == "hid" ? kHid : kUsb, cfg::readTextFile(e.path().string(), "config")), "accepted") << e.path();
    ++files;
  }
  EXPECT_EQ(errorOf(kTissues, shipped("tissues.json")), "accepted");
  EXPECT_GE(files, 11);
}

}  // namespace
}  // namespace microsim

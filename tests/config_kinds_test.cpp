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

const Parse kScenario = [](const std::string& t, const std::string& s) { (void)parseScenario(t, s, kConfig); };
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

TEST(ConfigKinds, TissueTableTyposAreRefused) {
  const std::string text = shipped("tissues.json");
  EXPECT_EQ(errorOf(kTissues, text), "accepted");
  expectTypoNamed(kTissues, edit(text, "\"removal_per_s\"", "\"removal_per_sec\""), "tissues.0.removal_per_sec",
                  "removal_per_s");
  expectTypoNamed(kTissues, edit(text, "\"tissues\"", "\"tissue\""), "tissue", "tissues");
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

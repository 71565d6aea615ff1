// microsim check: reads config files the way the simulator does, so that an
// instructor or an integrator learns of a typo before a session, not after it.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "devices/hid_map.h"
#include "devices/sim_probe.h"
#include "rt/bench/bench_settings.h"
#include "devices/usb_config.h"
#include "render/transfer_function.h"
#include "rt/cli/cli_common.h"
#include "rt/sim/scenario.h"
#include "scene/config_reader.h"
#include "scene/error.h"
#include "scene/raw_reader.h"
#include "scene/tissue.h"

namespace microsim::cli {
namespace fs = std::filesystem;
namespace {

// The kinds of config file, named as their schemas are (config/schema/KIND.schema.json).
constexpr std::string_view kKinds[]{"scenario", "tf", "tissues", "instruments", "probe", "device-hid", "device-usb", "raw-sidecar",
                                    "bench-script"};

// A file's kind: --kind, else its "$schema" ("../schema/tf.schema.json"), else the
// folder it sits in (scenarios/, tf/, probe/, devices/) or its name (tissues.json).
std::string kindOf(const std::string& path, const std::string& forced) {
  if (!forced.empty()) {
    if (forced == "device") return "device-" + std::string(deviceConfigBackend(path) == "hid" ? "hid" : "usb");
    return forced;
  }
  const cfg::Json j = cfg::parseObjectText(cfg::readTextFile(path, "config file"), path);
  if (j.contains(cfg::kSchemaKey) && j[cfg::kSchemaKey].is_string()) {
    std::string name = fs::path(j[cfg::kSchemaKey].get<std::string>()).filename().string();
    const std::string suffix = ".schema.json";
    if (name.size() > suffix.size() && name.ends_with(suffix)) {
      name.resize(name.size() - suffix.size());
      for (std::string_view k : kKinds)
        if (k == name) return name;
    }
    throw InputError(path, "field '$schema': '" + j[cfg::kSchemaKey].get<std::string>() +
                               "' names no microsim schema (config/schema/KIND.schema.json)");
  }
  const std::string folder = fs::path(path).parent_path().filename().string();
  if (folder == "scenarios") return "scenario";
  if (folder == "tf") return "tf";
  if (folder == "probe") return "probe";
  if (folder == "bench") return "bench-script";
  if (folder == "devices") return "device-" + std::string(deviceConfigBackend(path) == "hid" ? "hid" : "usb");
  if (fs::path(path).filename() == "tissues.json") return "tissues";
  if (fs::path(path).filename() == "instruments.json") return "instruments";
  throw InputError(path, "cannot tell what kind of config this is: give --kind or a \"$schema\"");
}

// Reads one file as `kind`; a scenario's tissue table, transfer functions and probe
// script are read too. Returns a line saying what was read.
std::string check(const std::string& path, const std::string& kind) {
  if (kind == "scenario") {
    const Scenario s = loadScenario(path);
    std::string also;
    if (!s.tissues.empty()) {
      (void)TissueTable::load(s.tissues);
      also += " " + s.tissues;
    }
    if (!s.instruments.empty()) also += " " + s.instruments;  // read by loadScenario
    for (const std::string& tf : {s.tf, s.microscope_tf})
      if (!tf.empty()) {
        (void)TransferFunction::load(tf);
        also += " " + tf;
      }
    (void)ProbeScript::load(s.probe_script);
    also += " " + s.probe_script;
    return "scenario '" + s.name + "' on " + s.volume + "; also read:" + also;
  }
  if (kind == "tf") {
    (void)TransferFunction::load(path);
    return "transfer function";
  }
  if (kind == "tissues") {
    (void)TissueTable::load(path);
    return "tissue table";
  }
  if (kind == "instruments") return "instrument table: " + InstrumentTable::load(path).names();
  if (kind == "probe") {
    const ProbeScript p = ProbeScript::load(path);
    return "probe script, " + std::to_string(p.waypoints.size()) + " waypoints";
  }
  if (kind == "device-hid") return "HID device map '" + HidMap::load(path).name + "'";
  if (kind == "device-usb") {
    const UsbProbeConfig c = UsbProbeConfig::load(path);
    return c.backend + " device config '" + c.name + "'";
  }
  if (kind == "bench-script") {
    const bench::BenchSettings b = bench::BenchSettings::load(path);
    return "probe-test script, " + std::to_string(b.steps.size()) + " steps";
  }
  if (kind == "raw-sidecar") {
    (void)parseRawSidecar(cfg::readTextFile(path, "raw sidecar"), path, fs::path(path).parent_path().string());
    return "raw volume sidecar";
  }
  std::string list;
  for (std::string_view k : kKinds) list += (list.empty() ? "" : ", ") + std::string(k);
  throw InputError("--kind", "'" + kind + "' is not one of " + list + " or device");
}

}  // namespace

void addCheckCommand(CLI::App& app, Runner& run) {
  struct Args {
    std::vector<std::string> files;
    std::string kind;
    bool quiet = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand(
      "check", "read config files as the simulator does (unknown keys, types, ranges) and report the first problem in each");
  c->add_option("files", a->files, "scenario, transfer-function, tissue, instrument, probe-script, device or raw-sidecar JSON files")
      ->required();
  c->add_option("--kind", a->kind,
                "scenario, tf, tissues, instruments, probe, device, device-hid, device-usb, raw-sidecar or bench-script (default: from \"$schema\" or the folder)");
  c->add_flag("--quiet", a->quiet, "print only problems");
  c->callback([&run, a] {
    run = [a] {
      int bad = 0;
      for (const std::string& f : a->files) {
        try {
          const std::string what = check(f, kindOf(f, a->kind));
          if (!a->quiet) std::printf("%s: ok (%s)\n", f.c_str(), what.c_str());
        } catch (const InputError& e) {
          std::fprintf(stderr, "microsim: error: %s\n", e.what());
          ++bad;
        }
      }
      return bad ? kExitBadInput : kExitOk;
    };
  });
}

}  // namespace microsim::cli

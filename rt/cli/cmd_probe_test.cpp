// microsim probe-test: the integrator's bench. Checks a probe's reports, axes,
// workspace, force direction, force scale and stability; reports, and writes a
// calibrated config (rt/bench/probe_bench.h).
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "devices/falcon_emulator.h"
#include "devices/hid_map.h"
#include "devices/hid_probe.h"
#include "devices/probe_factory.h"
#include "devices/sim_probe.h"
#include "devices/usb_config.h"
#include "rt/bench/probe_bench.h"
#include "rt/cli/cli_common.h"
#include "rt/cli/mouse_pad.h"
#include "rt/realtime.h"
#include "rt/sim/view_setup.h"
#include "scene/error.h"

namespace microsim::cli {
namespace {

namespace fs = std::filesystem;

std::atomic<bool> g_stop{false};
extern "C" void onInterrupt(int) { g_stop.store(true); }

// The simulated probe's hand and reach at the bench.
constexpr double kSimReachMm = 60.0;

struct ProbeTestArgs {
  std::string device, device_config, device_path, firmware, probe_script, script, json, write_config, report;
  double max_force_n = 0.0;
};

std::string live(const bench::Sample& s) {
  char b[200];
  std::snprintf(b, sizeof b, "  %5.1f s  x %7.2f  y %7.2f  z %7.2f mm   force %5.2f %5.2f %5.2f N  %s%s", double(s.t_s),
                s.position_mm.x, s.position_mm.y, s.position_mm.z, s.force_n.x, s.force_n.y, s.force_n.z, ioStatusName(s.status),
                s.buttons ? "  [button]" : "");
  return b;
}

void writeText(const std::string& path, const std::string& text, const char* what) {
  std::ofstream f(path, std::ios::binary);
  f << text;
  f.close();
  if (!f) throw InputError(path, std::string("could not write the ") + what);
}

int probeTest(const ProbeTestArgs& a) {
  bench::BenchContext c;
  c.settings = a.script.empty() ? bench::BenchSettings{} : bench::BenchSettings::load(a.script);
  if (a.max_force_n > 0.0) c.settings.max_force_n = a.max_force_n;
  std::unique_ptr<Probe> probe;
  std::unique_ptr<bench::Integrator> hand;
  std::unique_ptr<MousePad> pad;
  std::string config;
  if (a.device == "sim") {
    ProbeScript ps;
    if (!a.probe_script.empty()) ps = ProbeScript::load(a.probe_script);
    ps.hand.on = true;
    auto sim = std::make_unique<SimProbe>(ps);
    hand = std::make_unique<bench::SimIntegrator>(*sim, glm::dvec3(-kSimReachMm), glm::dvec3(kSimReachMm), ps.hand.damping_n_s_per_mm);
    probe = std::move(sim);
    c.backend = "sim";
  } else if (a.device == "mouse") {
    pad = std::make_unique<MousePad>(a.script.empty() ? MousePad::kPerson : MousePad::kEmulated);
    probe = pad->makeProbe();
    if (pad->emulated()) hand = pad->makeIntegrator();
    c.backend = "mouse";
  } else if (isDeviceKind(a.device)) {
    config = !a.device_config.empty() || a.device == "hid"
                 ? a.device_config
                 : shippedConfig(a.device == "usb" ? "devices/microsim_usb_probe.json" : "devices/novint_falcon.json");
    DeviceProbe dp = makeDeviceProbe(a.device, config, a.device_path, a.firmware);
    c.backend = dp.backend;
    if (dp.backend == "hid") c.rate_mode = HidMap::load(config).rate_mode;
    if (dp.hid) dp.hid->clampToWorkspace(false);  // the bench sees what the device says, inside the workspace or not
    if (dp.backend == "falcon") c.newton_mm_per_count = UsbProbeConfig::load(config).geometry.newton_mm_per_count;
    if (dp.emulator) {
      const glm::dvec3 lo(-50.0, -50.0, 70.0), hi(50.0, 50.0, 160.0);  // the Falcon's published reach, about 4 in a side
      hand = std::make_unique<bench::FalconIntegrator>(*dp.emulator, 0.5 * (lo + hi), lo, hi);
    }
    probe = std::move(dp.probe);
  } else {
    throw InputError("--device", "'" + a.device + "' is not a probe the bench knows (sim, mouse, hid, usb, falcon, falcon-emulator)");
  }
  if (!c.settings.gravity_given && c.backend == "falcon") c.settings.gravity = glm::dvec3(0.0, -1.0, 0.0);
  // The bench's loop asks for SCHED_FIFO at RealtimeSettings' priority; the backend's
  // device thread, which feeds it, one step below (a loaded machine otherwise starves it).
  probe->setDeviceThreadPriority(RealtimeSettings{}.priority - 1);
  try {
    probe->open();
  } catch (const DeviceError& e) {
    std::fprintf(stderr, "microsim: error: %s\n", e.what());
    return kExitFailure;
  }
  const bool tty = isatty(fileno(stdout)) && a.json.empty();  // with --json, plain lines
  const bool wait_for_enter = tty && isatty(fileno(stdin)) && !c.settings.scripted && !pad;
  g_stop = false;
  // Ctrl+C: the loop zeroes the force and stops; without SA_RESTART, so a prompt waiting
  // for Enter returns too.
  struct sigaction on_int {}, before {};
  on_int.sa_handler = onInterrupt;
  sigemptyset(&on_int.sa_mask);
  on_int.sa_flags = 0;
  sigaction(SIGINT, &on_int, &before);
  bench::BenchIo io;
  io.before = [&](const std::string& step, const std::string& prompt) {
    std::printf("\n== %s\n%s\n", step.c_str(), prompt.c_str());
    if (wait_for_enter) {
      std::printf("Press Enter to start. ");
      std::fflush(stdout);
      std::string line;
      if (!std::getline(std::cin, line)) std::cin.clear();
    }
    std::fflush(stdout);
  };
  io.live = [&](const std::string&, const bench::Sample& s) {
    if (!tty) return;
    std::printf("\r%s\033[K", live(s).c_str());
    std::fflush(stdout);
  };
  io.after = [&](const bench::StepResult& r) {
    if (tty) std::printf("\r\033[K");
    const char* what = r.outcome == bench::StepResult::kPassed ? "PASS" : r.outcome == bench::StepResult::kFailed ? "FAIL" : "skip";
    std::printf("%s  %s\n", what, r.name.c_str());
    for (const std::string& n : r.notes) std::printf("      %s\n", n.c_str());
    for (const std::string& f : r.failures) std::printf("      FAIL: %s\n", f.c_str());
    std::fflush(stdout);
  };
  if (pad) io.idle = [&] { pad->pump(); };
  bench::BenchReport rep = bench::runBench(*probe, hand.get(), c, io, g_stop, MonotonicClockSource::instance(), true);
  sigaction(SIGINT, &before, nullptr);
  probe->setSafe();
  rep.device = a.device;
  rep.config = config;
  const std::string text = bench::reportText(rep);
  std::printf("\n%s", text.c_str());
  // The report beside the config, for the integrator's records (or where --report says).
  std::string report = a.report;
  if (report.empty() && !config.empty()) {
    const fs::path p(config);
    report = (p.parent_path() / (p.stem().string() + ".probe-test.txt")).string();
  }
  if (!report.empty()) {
    try {
      writeText(report, text, "report");
      std::printf("report written to %s\n", report.c_str());
    } catch (const InputError& e) {
      std::fprintf(stderr, "microsim: warning: %s\n", e.what());
    }
  }
  if (!a.json.empty()) writeText(a.json, bench::reportJson(rep, c).dump(2) + "\n", "JSON report");
  if (!a.write_config.empty()) {
    std::vector<std::string> changes;
    const std::string out = bench::calibratedConfig(config, a.write_config, c, &changes);
    writeText(a.write_config, out, "config");
    std::printf("config written to %s:", a.write_config.c_str());
    if (changes.empty()) std::printf(" as it was (nothing to correct)");
    for (const std::string& ch : changes) std::printf("\n  %s", ch.c_str());
    std::printf("\n");
  }
  if (rep.interrupted) return 130;
  return rep.passed() ? kExitOk : kExitFailure;
}

}  // namespace

void addProbeTestCommand(CLI::App& app, Runner& run) {
  auto a = std::make_shared<ProbeTestArgs>();
  CLI::App* c = app.add_subcommand("probe-test", "the integrator's bench: a probe's reports, axes, workspace, force direction, "
                                                 "force scale and stability; a report, and a calibrated config");
  c->add_option("--device", a->device, "sim, mouse, hid, usb, falcon or falcon-emulator")->required();
  c->add_option("--device-config", a->device_config, "the device config (config/devices/*.json); hid needs one");
  c->add_option("--device-path", a->device_path, "hid: the hidraw node (default: found by the config)");
  c->add_option("--firmware", a->firmware, "falcon: the firmware image, overriding the config's");
  c->add_option("--probe-script", a->probe_script, "sim: the probe script whose hand block is the handle (mass, damping)");
  c->add_option("--script", a->script, "answer the prompts from this file (steps, travel, mass, gravity, seconds): no waiting");
  c->add_option("--json", a->json, "write the report as JSON to this file");
  c->add_option("--write-config", a->write_config, "write the device config with the figures found to this file");
  c->add_option("--report", a->report, "write the text report here (default: beside the device config)");
  c->add_option("--max-force", a->max_force_n, "the bench's force cap [N] (default 4, or the script's; never above the device's)")
      ->check(CLI::Range(0.1, 20.0));
  c->callback([&run, a] { run = [a] { return probeTest(*a); }; });
}

}  // namespace microsim::cli

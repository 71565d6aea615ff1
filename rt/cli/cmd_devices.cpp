// microsim devices: what probe hardware is attached and which config matches it.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "devices/gpio.h"
#include "devices/hid_probe.h"
#include "devices/usb_config.h"
#include "devices/usb_link.h"
#include "rt/cli/cli_common.h"
#include "rt/sim/scenario.h"
#include "rt/sim/view_setup.h"
#include "scene/error.h"

namespace microsim::cli {
namespace {

struct DeviceConfigs {
  std::vector<std::pair<std::string, HidMap>> hid;
  std::vector<std::pair<std::string, UsbProbeConfig>> usb;  // usb and falcon backends
  std::vector<std::string> errors;                           // configs that did not load
};

DeviceConfigs deviceConfigs(const std::string& dir) {
  DeviceConfigs out;
  std::error_code ec;
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (e.path().extension() == ".json") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  for (const std::string& f : files) {
    try {
      const std::string backend = deviceConfigBackend(f);
      if (backend == "hid")
        out.hid.emplace_back(f, HidMap::load(f));
      else if (backend == "usb" || backend == "falcon")
        out.usb.emplace_back(f, UsbProbeConfig::load(f));
      else
        throw InputError(f, "field 'backend': '" + backend + "' is not hid, usb or falcon");
    } catch (const InputError& err) {
      std::fprintf(stderr, "microsim: error: %s\n", err.what());
      out.errors.push_back(err.what());
    }
  }
  return out;
}

std::string hex4(unsigned v) {
  char b[8];
  std::snprintf(b, sizeof b, "%04x", v & 0xffff);
  return b;
}

}  // namespace

void addDeviceCommands(CLI::App& app, Runner& run) {
  auto json_out = std::make_shared<bool>(false);
  auto dir = std::make_shared<std::string>();
  auto scenario = std::make_shared<std::string>();
  CLI::App* c = app.add_subcommand("devices", "list HID, USB and GPIO devices and the config that matches each");
  c->add_flag("--json", *json_out, "print as JSON");
  c->add_option("--device-configs", *dir, "the folder of device configs to match against (default: the config folder's devices/)");
  c->add_option("--scenario", *scenario, "whose GPIO lines to try (default config/scenarios/craniotomy.json)");
  c->callback([&run, json_out, dir, scenario] {
    run = [json_out, dir, scenario] {
      const DeviceConfigs configs = deviceConfigs(dir->empty() ? shippedConfig("devices") : *dir);
      nlohmann::json j = {{"hid", nlohmann::json::array()},
                          {"usb", nlohmann::json::array()},
                          {"gpio", nlohmann::json::array()},
                          {"config_errors", configs.errors}};
      // The devices are still listed when a config is bad, but the exit code says so.
      const int rc = configs.errors.empty() ? kExitOk : kExitBadInput;
      for (const HidDeviceInfo& d : listHidDevices()) {
        nlohmann::json e = {{"path", d.path},           {"vendor_id", hex4(d.vendor_id)}, {"product_id", hex4(d.product_id)},
                            {"usage_page", d.usage_page}, {"usage", d.usage},              {"interface", d.interface_number},
                            {"manufacturer", d.manufacturer}, {"product", d.product},      {"config", nullptr}};
        for (const auto& [file, map] : configs.hid)
          if (map.matches(d.vendor_id, d.product_id, d.usage_page, d.usage)) e["config"] = file;
        j["hid"].push_back(e);
      }
      for (const UsbDeviceInfo& d : listUsbDevices()) {
        nlohmann::json e = {{"bus", d.bus},
                            {"address", d.address},
                            {"vendor_id", hex4(d.vendor_id)},
                            {"product_id", hex4(d.product_id)},
                            {"config", nullptr}};
        for (const auto& [file, cfg] : configs.usb)
          if (cfg.vendor_id == d.vendor_id && cfg.product_id == d.product_id) {
            e["config"] = file;
            e["backend"] = cfg.backend;
            e["name"] = cfg.name;
          }
        for (const auto& [file, map] : configs.hid)  // a HID device also shows up as a USB device
          for (const HidMatch& m : map.match)
            if (m.vendor_id == d.vendor_id && m.product_id == d.product_id && e["config"].is_null()) {
              e["config"] = file;
              e["backend"] = "hid";
            }
        j["usb"].push_back(e);
      }
      for (const GpioChipInfo& g : listGpioChips())
        j["gpio"].push_back({{"name", g.name}, {"label", g.label}, {"lines", g.lines}});
      // The scenario's panel lines, each opened as run would and released again.
      j["gpio_lines"] = nlohmann::json::array();
      const Scenario sc = loadScenario(scenario->empty() ? shippedConfig("scenarios/craniotomy.json") : *scenario);
      const std::pair<const char*, const std::optional<GpioLineSpec>*> roles[] = {
          {"footswitch", &sc.gpio.footswitch}, {"clutch", &sc.gpio.clutch},     {"tick", &sc.gpio.tick},
          {"fault", &sc.gpio.fault},           {"zoom_in", &sc.gpio.zoom_in},    {"zoom_out", &sc.gpio.zoom_out},
          {"focus_in", &sc.gpio.focus_in},     {"focus_out", &sc.gpio.focus_out}};
      for (const auto& [role, spec] : roles) {
        if (!*spec) continue;
        const bool output = std::string(role) == "tick" || std::string(role) == "fault";
        nlohmann::json e = {{"role", role}, {"line", (*spec)->describe()}, {"direction", output ? "output" : "input"},
                            {"active_low", (*spec)->active_low}};
        try {
          (void)openGpioLine(**spec, output, "microsim devices");
          e["ok"] = true;
        } catch (const DeviceError& err) {
          e["ok"] = false;
          e["error"] = err.what();
        }
        j["gpio_lines"].push_back(e);
      }
      if (*json_out) {
        std::printf("%s\n", j.dump().c_str());
        return rc;
      }
      std::printf("HID devices (%zu):\n", j["hid"].size());
      for (const auto& e : j["hid"])
        std::printf("  %s  %s:%s usage %d/%d  %s %s  -> %s\n", e["path"].get<std::string>().c_str(),
                    e["vendor_id"].get<std::string>().c_str(), e["product_id"].get<std::string>().c_str(),
                    e["usage_page"].get<int>(), e["usage"].get<int>(), e["manufacturer"].get<std::string>().c_str(),
                    e["product"].get<std::string>().c_str(),
                    e["config"].is_null() ? "no config" : e["config"].get<std::string>().c_str());
      std::printf("USB devices (%zu):\n", j["usb"].size());
      for (const auto& e : j["usb"])
        std::printf("  bus %d addr %d  %s:%s  -> %s\n", e["bus"].get<int>(), e["address"].get<int>(),
                    e["vendor_id"].get<std::string>().c_str(), e["product_id"].get<std::string>().c_str(),
                    e["config"].is_null() ? "no config"
                                          : (e["config"].get<std::string>() + " (" + e["backend"].get<std::string>() + ")").c_str());
      std::printf("GPIO chips (%zu)%s\n", j["gpio"].size(), j["gpio"].empty() ? " (none: no gpiolib on this kernel, or no access)" : ":");
      for (const auto& e : j["gpio"])
        std::printf("  %s (%s), %d lines\n", e["name"].get<std::string>().c_str(), e["label"].get<std::string>().c_str(),
                    e["lines"].get<int>());
      std::printf("the scenario's GPIO lines (%zu)%s\n", j["gpio_lines"].size(), j["gpio_lines"].empty() ? " (none configured)" : ":");
      for (const auto& e : j["gpio_lines"])
        std::printf("  %-10s %s %s: %s\n", e["role"].get<std::string>().c_str(), e["line"].get<std::string>().c_str(),
                    e["direction"].get<std::string>().c_str(),
                    e["ok"].get<bool>() ? "ok" : e["error"].get<std::string>().c_str());
      return rc;
    };
  });
}

}  // namespace microsim::cli

// microsim devices: what probe hardware is attached and which config matches it.
#include <libusb.h>

#include <cstdio>
#include <filesystem>
#include <gpiod.h>
#include <nlohmann/json.hpp>

#include "devices/hid_probe.h"
#include "rt/cli_common.h"
#include "rt/render_setup.h"
#include "scene/error.h"

namespace microsim::cli {
namespace {

struct NamedMap {
  std::string file;
  HidMap map;
};

std::vector<NamedMap> deviceConfigs(const std::string& dir) {
  std::vector<NamedMap> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    if (e.path().extension() != ".json") continue;
    try {
      out.push_back({e.path().string(), HidMap::load(e.path().string())});
    } catch (const InputError& err) {
      std::fprintf(stderr, "warning: %s\n", err.what());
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
  CLI::App* c = app.add_subcommand("devices", "list HID, USB and GPIO devices and the config that matches each");
  c->add_flag("--json", *json_out, "print as JSON");
  c->add_option("--config-dir", *dir, "device configs to match against (default config/devices)");
  c->callback([&run, json_out, dir] {
    run = [json_out, dir] {
      const std::vector<NamedMap> configs = deviceConfigs(dir->empty() ? configPath("devices") : *dir);
      nlohmann::json j = {{"hid", nlohmann::json::array()}, {"usb", nlohmann::json::array()}, {"gpio", nlohmann::json::array()}};
      for (const HidDeviceInfo& d : listHidDevices()) {
        nlohmann::json e = {{"path", d.path},           {"vendor_id", hex4(d.vendor_id)}, {"product_id", hex4(d.product_id)},
                            {"usage_page", d.usage_page}, {"usage", d.usage},              {"interface", d.interface_number},
                            {"manufacturer", d.manufacturer}, {"product", d.product},      {"config", nullptr}};
        for (const NamedMap& m : configs)
          if (m.map.matches(d.vendor_id, d.product_id, d.usage_page, d.usage)) e["config"] = m.file;
        j["hid"].push_back(e);
      }
      libusb_context* ctx = nullptr;
      if (libusb_init(&ctx) == 0) {
        libusb_device** list = nullptr;
        const ssize_t n = libusb_get_device_list(ctx, &list);
        for (ssize_t i = 0; i < n; ++i) {
          libusb_device_descriptor dd{};
          if (libusb_get_device_descriptor(list[i], &dd) != 0) continue;
          nlohmann::json e = {{"bus", libusb_get_bus_number(list[i])}, {"address", libusb_get_device_address(list[i])},
                              {"vendor_id", hex4(dd.idVendor)}, {"product_id", hex4(dd.idProduct)}, {"config", nullptr}};
          if (dd.idVendor == 0x0403 && dd.idProduct == 0xcb48) e["known"] = "Novint Falcon (not supported by this build yet)";
          for (const NamedMap& m : configs)
            for (const HidMatch& mm : m.map.match)
              if (mm.vendor_id == dd.idVendor && mm.product_id == dd.idProduct) e["config"] = m.file;
          j["usb"].push_back(e);
        }
        if (list) libusb_free_device_list(list, 1);
        libusb_exit(ctx);
      }
      gpiod_chip_iter* it = gpiod_chip_iter_new();
      if (it) {
        gpiod_chip* chip;
        gpiod_foreach_chip(it, chip) {
          j["gpio"].push_back({{"name", gpiod_chip_name(chip)}, {"label", gpiod_chip_label(chip)},
                               {"lines", gpiod_chip_num_lines(chip)}});
        }
        gpiod_chip_iter_free(it);
      }
      if (*json_out) {
        std::printf("%s\n", j.dump().c_str());
        return kExitOk;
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
        std::printf("  bus %d addr %d  %s:%s%s\n", e["bus"].get<int>(), e["address"].get<int>(),
                    e["vendor_id"].get<std::string>().c_str(), e["product_id"].get<std::string>().c_str(),
                    e.contains("known") ? ("  " + e["known"].get<std::string>()).c_str() : "");
      std::printf("GPIO chips (%zu)%s\n", j["gpio"].size(), j["gpio"].empty() ? " (none: no gpiolib on this kernel, or no access)" : ":");
      for (const auto& e : j["gpio"])
        std::printf("  %s (%s), %d lines\n", e["name"].get<std::string>().c_str(), e["label"].get<std::string>().c_str(),
                    e["lines"].get<int>());
      return kExitOk;
    };
  });
}

}  // namespace microsim::cli

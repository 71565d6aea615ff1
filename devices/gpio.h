#pragma once
// GPIO for the operating table: a footswitch (cut enable) and a clutch as debounced
// inputs, an output line toggled every haptic tick (put a scope on it to measure the
// real loop period), and a fault line raised while the probe is in its safe state.
// Lines are chosen by chip and line name or offset in config. GpioLine is the small
// interface the logic runs on: libgpiod (v1 API, Debian 12) on hardware, FakeGpioLine
// in tests (this kernel has no gpiolib, so nothing else can run the logic in CI).
// Line reads and writes are single ioctls: bounded, no allocation, no lock.
#include <memory>
#include <string>
#include <vector>

#include "devices/probe.h"

namespace microsim {

class GpioLine {
 public:
  virtual ~GpioLine() = default;
  // Haptic thread: -1 on an I/O error.
  virtual int get() noexcept = 0;
  virtual int set(int value) noexcept = 0;
};

class FakeGpioLine final : public GpioLine {
 public:
  int get() noexcept override { return fail ? -1 : value; }
  int set(int v) noexcept override {
    if (fail) return -1;
    value = v;
    ++writes;
    return 0;
  }
  int value = 0;
  bool fail = false;
  uint64_t writes = 0;
};

struct GpioLineSpec {
  std::string chip;   // "gpiochip0", a path, or a label
  std::string name;   // line name, or empty to use offset
  int offset = -1;
  bool active_low = false;
};

// A GPIO chip the kernel offers (libgpiod), for `microsim devices`.
struct GpioChipInfo {
  std::string name, label;
  int lines = 0;
};
// Every chip this process may open; empty without gpiolib or access. Setup time.
std::vector<GpioChipInfo> listGpioChips();

// Requests a line from libgpiod (setup time); throws DeviceError naming the chip and line.
std::unique_ptr<GpioLine> openGpioLine(const GpioLineSpec& spec, bool output, const std::string& consumer);

// A debounced input: the reported level changes only after the raw level has held
// for `ticks` consecutive samples.
class Debouncer {
 public:
  explicit Debouncer(int ticks = 5) noexcept : ticks_(ticks) {}
  bool update(bool raw) noexcept {
    if (raw == state_) count_ = 0;
    else if (++count_ >= ticks_) {
      state_ = raw;
      count_ = 0;
    }
    return state_;
  }
  bool state() const noexcept { return state_; }

 private:
  int ticks_, count_ = 0;
  bool state_ = false;
};

// Wraps a probe: ORs the footswitch (cut) and clutch into its buttons, toggles the
// tick line on every read, raises the fault line while the probe is in its safe
// state or a line fails. Every call is bounded and allocation-free.
class GpioPanel final : public Probe {
 public:
  GpioPanel(std::unique_ptr<Probe> inner, std::unique_ptr<GpioLine> footswitch, std::unique_ptr<GpioLine> clutch,
            std::unique_ptr<GpioLine> tick, std::unique_ptr<GpioLine> fault, int debounce_ticks = 5);
  void open() override { inner_->open(); }
  const ProbeCapabilities& capabilities() const noexcept override { return inner_->capabilities(); }
  IoStatus read(ProbeState& out, int64_t now_ns) noexcept override;
  IoStatus write(const ProbeCommand& cmd) noexcept override;
  void setSafe() noexcept override;
  uint64_t lineErrors() const noexcept { return line_errors_; }

 private:
  std::unique_ptr<Probe> inner_;
  std::unique_ptr<GpioLine> foot_, clutch_, tick_, fault_;
  Debouncer foot_db_, clutch_db_;
  int tick_level_ = 0;
  bool safe_ = false;
  uint64_t line_errors_ = 0;
};

}  // namespace microsim

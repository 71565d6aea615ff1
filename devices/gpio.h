#pragma once
// GPIO for the operating table: a footswitch (cut enable) and a clutch as debounced
// inputs, an output line toggled every haptic tick (put a scope on it to measure the
// real loop period), and a fault line raised while the probe is in its safe state.
// Lines are chosen by chip and line name or offset in config. GpioLine is the small
// interface the logic runs on: libgpiod (v1 API, Debian 12) on hardware, FakeGpioLine
// in tests (this kernel has no gpiolib, so nothing else can run the logic in CI).
// Line reads and writes are single ioctls: bounded, no allocation, no lock.
#include <atomic>
#include <memory>
#include <optional>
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
  int get() noexcept override { return fail ? -1 : value.load(); }
  int set(int v) noexcept override {
    if (fail) return -1;
    if (v && !value.load()) ++rises;
    value = v;
    ++writes;
    return 0;
  }
  // Relaxed atomics: a test thread sets an input or reads an output while the haptic
  // thread uses the line.
  std::atomic<int> value{0};
  std::atomic<bool> fail{false};
  std::atomic<uint64_t> writes{0}, rises{0};  // every set(); each 0 -> 1
};

struct GpioLineSpec {
  std::string chip;   // "gpiochip0", a path, or a label
  std::string name;   // line name, or empty to use offset
  int offset = -1;
  bool active_low = false;
  // "gpiochip0:17" or "gpiochip0:FOOTSWITCH", for messages.
  std::string describe() const { return chip + ":" + (name.empty() ? std::to_string(offset) : name); }
};

// The operating table's lines, as a scenario names them; absent roles are not used.
struct GpioPanelSpec {
  std::optional<GpioLineSpec> footswitch, clutch, tick, fault;
  std::optional<GpioLineSpec> irrigate;  // the irrigation pedal (an input): kButtonIrrigate while held
  // The microscope's pedals (inputs, read by the render thread): zoom and focus.
  std::optional<GpioLineSpec> zoom_in, zoom_out, focus_in, focus_out;
  int debounce_ticks = 5;
  bool any() const noexcept { return footswitch || clutch || tick || fault || irrigate; }
  bool anyPedal() const noexcept { return zoom_in || zoom_out || focus_in || focus_out; }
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

// Wraps a probe. With a footswitch, the footswitch alone is the cut button: the tool
// cuts only while it is held, whatever the device's own cut button says (a drill's
// pedal; the handpiece has none). The clutch line ORs into the clutch button (the
// haptic loop then moves the device without moving the tool). The tick line toggles
// on every read, for a scope; the fault line is high while the probe is in its safe
// state. A line that fails is counted, never fatal. Every call is bounded and
// allocation-free. Any line may be null (not configured).
class GpioPanel final : public Probe {
 public:
  GpioPanel(std::unique_ptr<Probe> inner, std::unique_ptr<GpioLine> footswitch, std::unique_ptr<GpioLine> clutch,
            std::unique_ptr<GpioLine> tick, std::unique_ptr<GpioLine> fault, int debounce_ticks = 5,
            std::unique_ptr<GpioLine> irrigate = nullptr);
  void open() override { inner_->open(); }
  const ProbeCapabilities& capabilities() const noexcept override { return inner_->capabilities(); }
  IoStatus read(ProbeState& out, int64_t now_ns) noexcept override;
  IoStatus write(const ProbeCommand& cmd) noexcept override;
  void setSafe() noexcept override;
  void setDeviceThreadPriority(int p) noexcept override { inner_->setDeviceThreadPriority(p); }
  bool deviceThreadRealtime() const noexcept override { return inner_->deviceThreadRealtime(); }
  uint64_t lineErrors() const noexcept { return line_errors_; }

 private:
  std::unique_ptr<Probe> inner_;
  std::unique_ptr<GpioLine> foot_, clutch_, tick_, fault_, irrigate_;
  Debouncer foot_db_, clutch_db_, irrigate_db_;
  int tick_level_ = 0;
  bool safe_ = false;
  uint64_t line_errors_ = 0;
};

// The microscope's foot pedals: zoom in and out, focus deeper and shallower, as
// debounced inputs polled once a render frame. A press is one step; held, a pedal
// repeats every `repeat_polls` polls after `hold_polls`. A line that fails reads as
// released and is counted. Render thread; bounded, no allocation.
class MicroscopePedals {
 public:
  enum Pedal : uint8_t { kZoomIn = 1, kZoomOut = 2, kFocusIn = 4, kFocusOut = 8 };
  MicroscopePedals(std::unique_ptr<GpioLine> zoom_in, std::unique_ptr<GpioLine> zoom_out,
                   std::unique_ptr<GpioLine> focus_in, std::unique_ptr<GpioLine> focus_out, int debounce_polls = 2,
                   int hold_polls = 15, int repeat_polls = 5);
  // The pedals that give a step this poll (Pedal bits).
  uint8_t poll() noexcept;
  uint64_t lineErrors() const noexcept { return line_errors_; }

 private:
  struct One {
    std::unique_ptr<GpioLine> line;
    Debouncer db;
    int held = 0;
  };
  One pedals_[4];
  int hold_, repeat_;
  uint64_t line_errors_ = 0;
};

}  // namespace microsim

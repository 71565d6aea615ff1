#include "devices/gpio.h"

#include <algorithm>

#include <gpiod.h>

namespace microsim {
namespace {

class LibgpiodLine final : public GpioLine {
 public:
  LibgpiodLine(gpiod_chip* chip, gpiod_line* line) : chip_(chip), line_(line) {}
  ~LibgpiodLine() override {
    gpiod_line_release(line_);
    gpiod_chip_close(chip_);
  }
  int get() noexcept override { return gpiod_line_get_value(line_); }
  int set(int v) noexcept override { return gpiod_line_set_value(line_, v); }

 private:
  gpiod_chip* chip_;
  gpiod_line* line_;
};

}  // namespace

std::vector<GpioChipInfo> listGpioChips() {
  std::vector<GpioChipInfo> out;
  gpiod_chip_iter* it = gpiod_chip_iter_new();
  if (!it) return out;
  gpiod_chip* chip;
  gpiod_foreach_chip(it, chip) {
    out.push_back({gpiod_chip_name(chip), gpiod_chip_label(chip), int(gpiod_chip_num_lines(chip))});
  }
  gpiod_chip_iter_free(it);
  return out;
}

std::unique_ptr<GpioLine> openGpioLine(const GpioLineSpec& s, bool output, const std::string& consumer) {
  gpiod_chip* chip = gpiod_chip_open_lookup(s.chip.c_str());
  if (!chip) throw DeviceError("GPIO chip '" + s.chip + "' not found (see `microsim devices`)");
  gpiod_line* line = !s.name.empty() ? gpiod_chip_find_line(chip, s.name.c_str())
                                     : (s.offset >= 0 ? gpiod_chip_get_line(chip, unsigned(s.offset)) : nullptr);
  if (!line) {
    gpiod_chip_close(chip);
    throw DeviceError("GPIO line '" + (s.name.empty() ? std::to_string(s.offset) : s.name) + "' not found on " + s.chip);
  }
  gpiod_line_request_config cfg{};
  cfg.consumer = consumer.c_str();
  cfg.request_type = output ? GPIOD_LINE_REQUEST_DIRECTION_OUTPUT : GPIOD_LINE_REQUEST_DIRECTION_INPUT;
  cfg.flags = s.active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
  if (gpiod_line_request(line, &cfg, 0) != 0) {
    gpiod_chip_close(chip);
    throw DeviceError("GPIO line on " + s.chip + " is busy or not permitted");
  }
  return std::make_unique<LibgpiodLine>(chip, line);
}

MicroscopePedals::MicroscopePedals(std::unique_ptr<GpioLine> zoom_in, std::unique_ptr<GpioLine> zoom_out,
                                   std::unique_ptr<GpioLine> focus_in, std::unique_ptr<GpioLine> focus_out,
                                   int debounce_polls, int hold_polls, int repeat_polls)
    : pedals_{{std::move(zoom_in), Debouncer(debounce_polls)},
              {std::move(zoom_out), Debouncer(debounce_polls)},
              {std::move(focus_in), Debouncer(debounce_polls)},
              {std::move(focus_out), Debouncer(debounce_polls)}},
      hold_(hold_polls),
      repeat_(std::max(1, repeat_polls)) {}

uint8_t MicroscopePedals::poll() noexcept {
  uint8_t steps = 0;
  for (int i = 0; i < 4; ++i) {
    One& p = pedals_[i];
    if (!p.line) continue;
    const int v = p.line->get();
    if (v < 0) ++line_errors_;
    if (!p.db.update(v > 0)) {
      p.held = 0;
      continue;
    }
    // Down: a step on the press, then one every repeat_ polls once held past hold_.
    if (p.held == 0 || (p.held >= hold_ && (p.held - hold_) % repeat_ == 0)) steps |= uint8_t(1u << i);
    ++p.held;
  }
  return steps;
}

GpioPanel::GpioPanel(std::unique_ptr<Probe> inner, std::unique_ptr<GpioLine> footswitch, std::unique_ptr<GpioLine> clutch,
                     std::unique_ptr<GpioLine> tick, std::unique_ptr<GpioLine> fault, int debounce_ticks,
                     std::unique_ptr<GpioLine> irrigate)
    : inner_(std::move(inner)),
      foot_(std::move(footswitch)),
      clutch_(std::move(clutch)),
      tick_(std::move(tick)),
      fault_(std::move(fault)),
      irrigate_(std::move(irrigate)),
      foot_db_(debounce_ticks),
      clutch_db_(debounce_ticks),
      irrigate_db_(debounce_ticks) {}

IoStatus GpioPanel::read(ProbeState& out, int64_t now_ns) noexcept {
  if (tick_) {
    tick_level_ ^= 1;
    if (tick_->set(tick_level_) < 0) ++line_errors_;
  }
  const IoStatus st = inner_->read(out, now_ns);
  uint32_t extra = 0;
  if (foot_) {
    const int v = foot_->get();
    if (v < 0) ++line_errors_;
    out.buttons &= ~uint32_t(kButtonCut);  // the pedal, not the handpiece, decides
    if (foot_db_.update(v > 0)) extra |= kButtonCut;
  }
  if (clutch_) {
    const int v = clutch_->get();
    if (v < 0) ++line_errors_;
    if (clutch_db_.update(v > 0)) extra |= kButtonClutch;
  }
  if (irrigate_) {
    const int v = irrigate_->get();
    if (v < 0) ++line_errors_;
    if (irrigate_db_.update(v > 0)) extra |= kButtonIrrigate;
  }
  out.buttons |= extra;
  return st;
}

IoStatus GpioPanel::write(const ProbeCommand& cmd) noexcept {
  if (safe_ && fault_) (void)fault_->set(0);
  safe_ = false;
  return inner_->write(cmd);
}

void GpioPanel::setSafe() noexcept {
  inner_->setSafe();
  if (fault_ && fault_->set(1) < 0) ++line_errors_;
  safe_ = true;
}

}  // namespace microsim

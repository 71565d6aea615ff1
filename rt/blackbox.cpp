#include "rt/blackbox.h"

#include <algorithm>
#include <climits>

#include <cstdio>
#include <stdexcept>

#include "rt/tick_outcome.h"

namespace microsim {

TickRecord blackBoxRecordOf(const TickOutcome& t) noexcept {
  TickRecord r;
  r.tick = t.tick;
  r.time_ns = t.in->now_ns;
  r.period_error_ns = t.period_error_ns;
  r.work_ns = t.work_ns;
  for (int a = 0; a < 3; ++a) {
    r.device_scene_mm[a] = float(t.device_scene_mm[a]);
    r.tool_scene_mm[a] = float(t.tool_scene_mm[a]);
    r.force_scene_n[a] = float(t.force_scene_n[a]);
  }
  r.buttons = t.buttons;
  r.io_status = uint8_t(t.io_status);
  r.safe = t.safe ? 1 : 0;
  r.cutting = t.cutting ? 1 : 0;
  return r;
}

BlackBox::BlackBox(size_t capacity) : ring_(capacity > 0 ? capacity : 1) {}

void BlackBox::record(const TickRecord& r) noexcept {
  if (frozen_.load(std::memory_order_acquire)) return;
  ring_[written_ % ring_.size()] = r;
  ++written_;
}

bool BlackBox::takeSnapshot(std::vector<TickRecord>& out) {
  if (!frozen()) return false;
  out.clear();
  const uint64_t n = std::min<uint64_t>(written_, ring_.size());
  for (uint64_t i = written_ - n; i < written_; ++i) out.push_back(ring_[i % ring_.size()]);
  frozen_.store(false, std::memory_order_release);
  return true;
}

void BlackBox::writeCsv(const std::string& path, const std::vector<TickRecord>& records) {
  FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error(path + ": cannot write the black-box log");
  std::fprintf(f, "tick,time_ns,period_error_us,work_us,device_x_mm,device_y_mm,device_z_mm,proxy_x_mm,proxy_y_mm,"
                  "proxy_z_mm,force_x_n,force_y_n,force_z_n,buttons,io_status,safe,cutting\n");
  for (const TickRecord& r : records)
    std::fprintf(f, "%llu,%lld,%.3f,%.3f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.5f,%.5f,%.5f,%u,%u,%u,%u\n",
                 (unsigned long long)r.tick, (long long)r.time_ns, r.period_error_ns / 1000.0, r.work_ns / 1000.0,
                 r.device_scene_mm[0], r.device_scene_mm[1], r.device_scene_mm[2], r.tool_scene_mm[0], r.tool_scene_mm[1], r.tool_scene_mm[2],
                 r.force_scene_n[0], r.force_scene_n[1], r.force_scene_n[2], r.buttons, r.io_status, r.safe, r.cutting);
  if (std::fclose(f) != 0) throw std::runtime_error(path + ": writing the black-box log failed");
}

}  // namespace microsim

#include "render/window_placement.h"

#include <algorithm>

namespace microsim {
namespace {

// r moved (not resized) to lie within a, as far as it can.
MonitorRect within(MonitorRect r, const MonitorRect& a) noexcept {
  r.x = std::max(a.x, std::min(r.x, a.right() - r.w));
  r.y = std::max(a.y, std::min(r.y, a.bottom() - r.h));
  return r;
}

}  // namespace

WindowPlacement placeWindows(int micro_w, int micro_h, int console_w, int console_h, std::span<const MonitorRect> areas,
                             int micro_monitor, int console_monitor, int frame) noexcept {
  WindowPlacement p;
  p.microscope = {0, 0, micro_w, micro_h};
  p.console = {0, 0, console_w, console_h};
  if (areas.empty()) return p;
  const int n = int(areas.size());
  const int m = micro_monitor >= 0 && micro_monitor < n ? micro_monitor : 0;
  const MonitorRect& ma = areas[size_t(m)];
  p.microscope = within({ma.x + frame, ma.y + frame, micro_w, micro_h}, ma);
  if (console_monitor >= 0 && console_monitor < n && console_monitor != m) {
    const MonitorRect& ca = areas[size_t(console_monitor)];
    p.console = within({ca.x + frame, ca.y + frame, console_w, console_h}, ca);
    return p;
  }
  // 1. Beside, on the microscope's monitor.
  const MonitorRect beside{p.microscope.right() + 2 * frame, p.microscope.y, console_w, console_h};
  if (beside.right() <= ma.right() && beside.bottom() <= ma.bottom()) {
    p.console = beside;
    return p;
  }
  // 2. The next monitor, unless the console was asked to share the microscope's.
  if (n > 1 && console_monitor != m) {
    const MonitorRect& na = areas[size_t((m + 1) % n)];
    p.console = within({na.x + frame, na.y + frame, console_w, console_h}, na);
    return p;
  }
  // 3. Below, kept within the work area.
  p.console = within({p.microscope.x, p.microscope.bottom() + 2 * frame, console_w, console_h}, ma);
  return p;
}

}  // namespace microsim

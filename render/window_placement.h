#pragma once
// Where the microscope window and the supervisor console go when no window manager
// places them (a kiosk-style station, Xvfb): both would open at (0, 0), the console over
// the microscope. Pure geometry on the monitors' work areas (GLFW's, in screen
// coordinates); no GL. Any thread; allocates nothing.
//
// The microscope goes at its monitor's work-area corner. The console goes
//   1. beside it (to its right) when both fit on that monitor;
//   2. else on the next monitor;
//   3. else below it;
// always within a monitor's work area (moved up, overlapping, when it cannot fit below).
// A monitor asked for (--microscope-monitor, --console-monitor) is kept.
#include <span>

namespace microsim {

struct MonitorRect {
  int x = 0, y = 0, w = 0, h = 0;
  int right() const noexcept { return x + w; }
  int bottom() const noexcept { return y + h; }
};

struct WindowPlacement {
  MonitorRect microscope, console;
};

// areas: each monitor's work area, the primary first. monitor indices -1: not asked for.
// frame: the window manager's decoration around a window (0 without one).
WindowPlacement placeWindows(int micro_w, int micro_h, int console_w, int console_h, std::span<const MonitorRect> areas,
                             int micro_monitor = -1, int console_monitor = -1, int frame = 0) noexcept;

}  // namespace microsim

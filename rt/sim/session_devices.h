#pragma once
// The devices a session opens: the probe the options ask for, wrapped in the scenario's
// GPIO panel, and the microscope's pedals. Setup time (main thread, before any
// real-time thread starts); allocates; throws InputError for a bad choice or config and
// DeviceError naming the scenario's line that would not open.
#include <memory>

#include "devices/gpio.h"
#include "devices/mouse_probe.h"
#include "devices/probe.h"
#include "rt/sim/scenario.h"
#include "rt/sim/simulator.h"

namespace microsim {

// The probe the options ask for (not yet opened). extent_mm: the scan's, for the mouse.
std::unique_ptr<Probe> makeSessionProbe(const SimOptions& o, const Scenario& sc, const glm::dvec3& extent_mm, MouseInput& mouse);

// The probe behind the scenario's GPIO panel: footswitch, clutch, tick, fault and
// irrigation lines. open_line: empty for libgpiod.
std::unique_ptr<Probe> withGpioPanel(std::unique_ptr<Probe> probe, const GpioPanelSpec& spec, const GpioLineOpener& open_line);

// The microscope's zoom and focus pedals, opened as the panel's lines are.
std::unique_ptr<MicroscopePedals> microscopePedals(const GpioPanelSpec& spec, const GpioLineOpener& open_line);

}  // namespace microsim

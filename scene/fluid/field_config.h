#pragma once
// What the operating field (scene/fluid/operating_field.h) is told: the head's
// orientation on the table, how often it steps, and what each instrument on the tray
// does to blood. From the scenario's "bleeding" object (rt/sim/scenario.cpp) and the
// instrument table; plain data.
#include <array>

#include <glm/glm.hpp>

#include "scene/cutting.h"

namespace microsim {

struct FieldTool {
  double tip_radius_mm = 1.0;
  double blood_suction_ml_per_s = 0.0;  // an aspirator: what it takes up while on [mL/s]
  double coagulate_s = 0.0;             // the bipolar: pedal time on a source that seals it [s]
};

struct FieldConfig {
  bool enabled = true;
  // Down, in the scan's frame (unit): where blood settles. The default, -z, is the
  // scan's inferior direction: the head lies with its vertex up, the opening facing the
  // microscope above it.
  glm::dvec3 gravity{0.0, 0.0, -1.0};
  int step_ticks = 20;              // haptic ticks per step (50 Hz at 1 kHz)
  double period_s = 0.001;          // one haptic tick [s]
  double irrigation_ml_per_s = 1.0; // the rinse's flow while irrigating [mL/s]
  double reach_mm = 1.0;            // how far past its tip an instrument takes up blood or seals a source [mm]
  double merge_mm = 3.0;            // a cut this near an open source of its tissue feeds it, rather than opening another [mm]
  double vessel_radius_mm = 1.0;    // the cut vessel's lumen (the scenario's vessel, where it draws one) [mm]
  std::array<FieldTool, kMaxTrayTools> tools{};
};

// The flags a kField record carries in its `law` byte.
enum FieldFlag : uint8_t {
  kFieldSwitchOn = 1u << 0,  // the instrument's pedal (the cut button) is down and the probe is live
  kFieldIrrigate = 1u << 1,  // the rinse is running
};

}  // namespace microsim

#pragma once
// A training scenario (config/scenarios/*.json): which scan, labels and tumour, the
// tissue table and transfer function, the simulated probe's script, the tool, and
// the microscope and supervisor views. A scenario lists variants; the first whose
// volume is present is used (the real head scan when mricron-data is installed,
// else the phantom). Relative paths resolve against the scenario file's folder's
// parent (the config/ folder). Setup time; throws InputError naming the field.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "devices/gpio.h"
#include "render/atlas_borders.h"
#include "render/preintegration.h"
#include "render/instruments.h"
#include "rt/audio/instrument_synth.h"
#include "scene/fluid/field_config.h"
#include "rt/sim/screens.h"
#include "scene/instruments/instrument.h"
#include "scene/llo.h"
#include "scene/metrics.h"
#include "scene/volume_source.h"

namespace microsim {

struct ViewSpec {
  glm::dvec3 target_mm{0.0};
  bool has_target = false;       // false: the volume's centre
  double azimuth_deg = 30, elevation_deg = 30, distance_mm = 0, fov_deg = 30;
  int width = 512, height = 512;
  double stereo_base_mm = 0.0;
};

// One instrument the trainee can pick up (the scenario's "tool", then its "tools"):
// "kind" names an instrument of the instrument table (config/instruments.json), and the
// scenario may size it within the tray's range and choose a drill's burr.
struct ToolSpec {
  InstrumentKind kind = InstrumentKind::kProbe;  // the mesh drawn (the instrument's look)
  double radius_mm = 2.0;        // the tip: what cuts and touches
  double shaft_radius_mm = 0.0;  // the drawn shaft (0: the look's own proportion of the tip)
  double shaft_length_mm = 60.0;
  std::string name;              // the instrument's name ("drill")
  InstrumentSpec spec;           // its physics, as the haptic loop uses it
};
inline constexpr size_t kMaxTools = 8;

struct Scenario {
  std::string name;
  std::string volume;             // as loadVolume takes it
  SourceOptions source;
  LloParams encode;
  std::string tissues, tf, microscope_tf, probe_script;
  // The instrument table the tools were read from ("" : the built-in one) and its text.
  std::string instruments, instruments_json;
  InstrumentKind tool = InstrumentKind::kProbe;
  double tool_radius_mm = 2.0;        // the tip: what cuts and touches
  double tool_shaft_radius_mm = 0.0;  // 0: the kind's own proportion of the tip
  double tool_shaft_length_mm = 60.0;
  // Every instrument on the tray: [0] is `tool` (the fields above), the rest from the
  // "tools" array; the T key changes between them (at most kMaxTools).
  std::vector<ToolSpec> tools;
  ViewSpec microscope, supervisor;
  size_t spare_nodes = 16384, spare_bricks = 8192;
  // The segmentation's islands under this many voxels merge into the tissue around them
  // at load (scene/label_islands.h); 0 or 1: the labels as read.
  size_t min_island_voxels = 27;
  AtlasBorders atlas_borders = AtlasBorders::kCopied;  // the renderer's brick atlas
  // How the dense renderer's rays classify (render/preintegration.h): pre-integrated
  // (sharper, about 1.5-1.9x the frame time where the scan has labels) or post.
  Classification classification = Classification::kPre;
  // The renderer's texture budget [MB]; 0: its default (1 GiB). A scan that does not fit
  // is drawn from a paged brick atlas (render/octant_renderer.h).
  double texture_budget_mb = 0.0;
  double blackbox_seconds = 10.0;  // how much of the haptic history a black-box dump holds
  GpioPanelSpec gpio;              // the operating table's lines (devices/gpio.h); none by default
  ScoringConfig scoring;           // the metrics' windows and the composite score's weights (scene/metrics.h)
  DisplayConfig display;           // the windows: layout, stereo mode, sizes, monitors (rt/sim/screens.h)
  double convergence_mm = 0.0;     // stereo: the eyes converge this far along the view (0: at the microscope's target)
  double warn_distance_mm = 3.0;   // HUD: warn when the tool tip is this near a critical structure
  double frame_rate_hz = 30.0;     // the render loop's rate and the frame-time governor's budget (--frame-rate overrides)
  SynthSettings audio;             // the instruments' sound: volume, the warning tones (rt/audio/instrument_synth.h)
  // The operating field (scene/fluid/): gravity, its step, irrigation; the tools' parts
  // filled from `tools`, the vessel's lumen from the variant's vessel. Its step_ticks
  // assume the 1 kHz haptic period.
  FieldConfig bleeding;
  std::string file;               // where it was read from
};

// Reads the scenario at path. Every relative path in it resolves against path's own
// folder (config/scenarios/ for the shipped ones: "../tissues.json"); a file the chosen
// variant needs that is missing is an InputError naming the scenario, the key and the
// resolved path.
Scenario loadScenario(const std::string& path);
// Parses scenario text; relative paths resolve against base_dir (the scenario file's
// folder; for a recording's, the folder recorded with it).
// `instruments`, when given, is the table the tools are read from (a recording's),
// instead of the one the scenario names.
// confine: for a scenario read from a recording, the folders every path it names must
// lie in (scene/input_limits.h: refused unless --allow-outside-paths); null: any path.
Scenario parseScenario(std::string_view json, const std::string& source, const std::string& base_dir,
                       const InstrumentTable* instruments = nullptr, const std::vector<std::string>* confine = nullptr);

}  // namespace microsim

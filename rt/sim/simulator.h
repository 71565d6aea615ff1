#pragma once
// Wires the running simulator: loads a scenario, encodes its scan once into two LLO
// copies (haptic and render), opens the probe, starts the 1 kHz haptic thread and runs
// the 30 Hz render loop on the calling thread until the script ends, the time is up
// or the window closes. Setup time around a real-time core.
#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "devices/gpio.h"
#include "devices/probe.h"
#include "rt/audio/sound_thread.h"
#include "rt/cpu_plan.h"
#include "rt/haptic_loop.h"
#include "rt/sim/render_loop.h"
#include "rt/sim/scenario.h"
#include "scene/fluid/operating_field.h"
#include "scene/scoring.h"

namespace microsim {

// What a running session shows on its progress line (main thread, while running).
struct LiveFigures {
  double seconds = 0.0;        // since the haptic thread started
  double total_seconds = 0.0;  // when the run will end; 0 when not known (a window, a real device)
  uint64_t edits = 0;          // cut records the haptic thread has sent
  double tumour_removed_fraction = 0.0;
  double period_error_p99_us = 0.0;
};

// The console's switches over a running session: any thread may set them; the
// simulator hands them to the haptic thread once a frame (and the P key toggles pause).
struct SessionControl {
  std::atomic<bool> paused{false};  // the probe in its safe state, no contact, no cut
};

// Once a frame on the main thread, before the commands are applied: what a test (or a
// caller's script) sees of the session so far, and may push commands on.
struct FrameView {
  uint64_t frame = 0;
  double seconds = 0.0;
  uint64_t edits_sent = 0, edits_applied = 0;
  uint32_t resets = 0;
  bool paused = false;
};

// What the session's recording holds (SimOptions::record_path).
struct RecordingInfo {
  std::string path, checksum;       // checksum: CRC-32 of the file (fileChecksum)
  uint64_t ticks_written = 0, dropped_ticks = 0, events = 0, file_bytes = 0;
  double recorder_cpu_seconds = 0.0, max_write_ms = 0.0;
  std::string error;                // the recorder's first write error; empty when none
};

// Opens one GPIO line (output or input); the default asks libgpiod (openGpioLine).
using GpioLineOpener = std::function<std::unique_ptr<GpioLine>(const GpioLineSpec&, bool output)>;

// What tests reach into a session with; empty in the program.
struct SimTestHooks {
  std::atomic<int64_t>* render_stall_until_ns = nullptr;  // stall the render thread until then (CLOCK_MONOTONIC)
  std::atomic<int64_t>* record_stall_until_ns = nullptr;  // stall the recorder's writes until then
  GpioLineOpener open_gpio_line;                          // open the scenario's GPIO lines (empty: libgpiod)
};

struct SimOptions {
  std::string scenario;           // scenario JSON
  std::string device = "sim";     // sim | mouse | hid | usb | falcon
  std::string probe_script;       // overrides the scenario's script
  std::string device_config;      // hid: the device mapping (config/devices/*.json)
  std::string device_path;        // hid: a hidraw node, or empty to find one by the mapping
  std::string firmware;           // falcon: firmware image, overriding the config's
  bool headless = true;
  double seconds = 0.0;           // 0: until the script ends (sim) or the window closes
  bool loop_script = false;       // repeat the script (timing runs)
  bool incremental = true;        // redraw only the damaged part of the microscope view
  Lighting lighting{.on = true};  // the microscope's coaxial light (render/lighting.h)
  RealtimeSettings realtime;
  // "auto": with kAutoPinCpus or more CPUs, the haptic thread alone on the highest and every
  // other thread (render, llvmpipe, devices) on the rest; "off"; or a CPU number.
  std::string haptic_cpu = "auto";
  int64_t spin_ns = 0;            // haptic clock: spin this long before each deadline
  int render_width = 0, render_height = 0;  // 0: the scenario's microscope size
  double texture_budget_mb = 0.0;  // the renderer's texture budget [MB]; 0: the scenario's
  // Called about ten times a second on the main thread with the live figures.
  std::function<void(const LiveFigures&)> on_progress;
  // Where black-box dumps go (a device fault, the B key, SIGUSR1); "" is the current
  // folder. Each dump is also told to on_note (main thread), as it is written.
  std::string output_dir;
  std::function<void(const std::string&)> on_note;
  // Record every haptic tick to this HDF5 file (rt/record/session_file.h); "" for none.
  std::string record_path;
  std::string trainee = "anonymous";  // kept in the recording's metadata
  SessionControl* control = nullptr;  // the console's switches; nullptr: the simulator's own
  // "Take over from here": go on live from the state this recording had reached at
  // take_over_at_s (its scenario, not `scenario`); the new recording names its origin.
  std::string take_over_from;
  double take_over_at_s = 0.0;
  // Windows (not headless): layout, stereo, sizes, monitors, HUD (rt/sim/screens.h).
  DisplayOverrides display;
  // Windows: the frame-time governor (render/frame_governor.h): --governor on|off,
  // --min-render-scale; frame_rate_hz (--frame-rate) is the render loop's rate and the
  // governor's budget.
  GovernorConfig governor;
  double frame_rate_hz = 0.0;  // 0: the scenario's (display.frame_rate_hz, 30 by default)
  // Every input (keys, console, pedals, tests) goes through this queue; nullptr: the
  // simulator's own. on_frame runs once a frame before the queue is applied.
  ControlQueue* controls = nullptr;
  std::function<void(const FrameView&, ControlQueue&)> on_frame;
  // Windows: at the end, DIR/microscope.png and DIR/console.png (F12: DIR/shot-N-*.png,
  // DIR being output_dir when this is empty).
  std::string screenshot_dir;
  double warn_distance_mm = -1.0;  // HUD: the vessel warning's distance; < 0: the scenario's
  bool phase_timing = false;       // the render loop times each phase of its frames (timing)
  // The instruments' sound (rt/audio/sound_thread.h): "auto" plays it in a window and
  // not headless, "on" or "off"; audio_out also writes it to a WAV file.
  std::string audio = "auto";
  std::string audio_out;
  // The microscope's picture at this session time [s], drawn afresh (SimResult::picture_at); < 0: none.
  double picture_at_s = -1.0;
  SimTestHooks test;
};


struct SimResult {
  Scenario scenario;
  bool sound = false;  // the audio thread ran
  SoundReport sound_report;
  HapticStats haptic;
  RenderStats render;
  Score score;
  uint64_t edits_sent = 0, edits_applied = 0, edits_lost = 0;
  size_t full_volume_bytes = 0, texture_bytes = 0;
  size_t texture_budget = 0;  // [bytes] the renderer's
  bool paged = false;         // the scan did not fit the budget: a paged brick atlas drew it
  size_t bricks_paged_in = 0, bricks_evicted = 0;
  std::string proxies, classification;  // the renderer that drew the views, and how it classified
  // Level of detail (render/level_of_detail.h): the dense scan's mip levels, the
  // coarsest holding its detail, and the coarsest the last eye and supervisor draws
  // could sample.
  int lod_levels = 1, detail_level = 0, eyes_max_level = 0, supervisor_max_level = 0;
  double seconds = 0.0;
  std::string probe_name;
  bool force_from_contact_model = false;  // the device renders no force: force metrics are the contact's
  double voxel_mm3 = 1.0;                 // one voxel of the scan
  Image microscope, supervisor;   // final pictures, each drawn afresh
  Image picture_at;               // SimOptions::picture_at_s's microscope picture (empty when not asked or not reached)
  Camera microscope_camera;       // the trainee's view at the end (zoomed, focused, moved)
  Image microscope_live;          // the render loop's own last microscope frame (incremental)
  std::string realtime_warning;
  CpuPlan cpus;  // what the run's threads were given
  std::vector<std::string> blackbox_files;  // the dumps written, in order
  std::string llo_checksum;        // the haptic LLO at the end (lloChecksum)
  std::string render_llo_checksum; // the render thread's copy at the end (the same when no edit was lost)
  std::string initial_llo_checksum;
  uint32_t resets = 0;
  std::vector<std::string> screenshots;   // the files written (F12 and --screenshot)
  std::vector<glm::ivec2> window_sizes;   // framebuffer sizes: microscope, console
  std::vector<glm::ivec2> window_positions;  // where they were on the screen at the end
  std::vector<std::string> window_titles;
  SessionMetrics metrics;          // the whole session (scene/metrics.h); score.score is its composite
  std::vector<SessionMetrics> metric_windows;  // the same over the scenario's windows (5 s)
  std::vector<std::string> tissue_names;       // labels 0..kMetricLabels-1
  std::optional<RecordingInfo> recording;
  // The operating field (scene/fluid/): whether it ran, its figures, sources and checksum
  // at the end, and its step's work on the field thread.
  double frame_rate_hz = 30.0;  // the render loop's rate (and the governor's budget): --frame-rate, or the scenario's
  bool field = false;
  FieldMetrics field_metrics;
  std::vector<BleedingSource> field_sources;
  std::vector<FieldSample> field_history;
  std::string field_checksum;
  uint64_t field_records = 0, field_lost = 0;
  double field_step_p50_us = 0.0, field_step_p99_us = 0.0;
};

SimResult runSimulation(const SimOptions& opts);

// The operating field's configuration for a scenario's session at the haptic period.
FieldConfig fieldConfigFor(const Scenario& sc, int64_t period_ns);

// The scenario's scan as the haptic LLO starts (an .llo file loaded, or a volume
// encoded), with the scenario's spare pools. Setup time; throws InputError.
Llo loadScenarioLlo(const Scenario& sc);

// The render loop's views, transfer function, light and tool for a scenario (width,
// height: the microscope view's size; 0 for the scenario's). Setup; throws InputError.
RenderLoopConfig sceneRenderConfig(const Scenario& sc, const Llo::Meta& meta, bool headless, const Lighting& lighting,
                                   int width = 0, int height = 0);

// The scenario's instruments into the haptic config (tool 0 and the others), with the
// shaft's axis for a device without orientation (the microscope's).
void toolsInto(HapticConfig& hc, const Scenario& sc, const Llo::Meta& meta);

// Camera for a scenario view over an LLO.
Camera cameraFor(const ViewSpec& v, const Llo::Meta& meta);

}  // namespace microsim

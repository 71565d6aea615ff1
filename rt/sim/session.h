#pragma once
// One simulator session, in the order it runs (runSimulation drives it):
//   build()    loads the scenario and its scan into the haptic and render copies, opens
//              the probe and the scenario's GPIO lines, and makes the haptic loop, the
//              recording, the operating field, the render loop and the sound;
//   start()    opens the windows (or the headless context), then starts the recorder,
//              the sound, the field and the 1 kHz haptic thread, in that order;
//   onFrame()  once a frame on the render (main) thread: inputs, the script's tool
//              changes, the console and the progress line; false when the session ends;
//   apply()    what one command does (keys, the console, pedals and tests come here);
//   harvest()  stops the threads and gathers the result.
// Main thread throughout. build() and harvest() allocate, open files and devices and
// throw InputError or DeviceError; onFrame() allocates (the console) but never waits
// for the haptic thread. The destructor stops every thread the session started, also
// when something threw part way.
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "devices/gpio.h"
#include "devices/lockfree/latest_value.h"
#include "devices/mouse_probe.h"
#include "devices/probe.h"
#include "devices/sim_probe.h"
#include "rt/audio/sound_thread.h"
#include "rt/cpu_plan.h"
#include "rt/field_loop.h"
#include "rt/haptic_loop.h"
#include "rt/record/recorder.h"
#include "rt/record/replay_probe.h"
#include "rt/scene_buffer.h"
#include "rt/sim/blackbox_dump.h"
#include "rt/sim/controls.h"
#include "rt/sim/render_loop.h"
#include "rt/sim/replay.h"
#include "rt/sim/session_ui.h"
#include "rt/sim/simulator.h"
#include "devices/lockfree/spsc_ring.h"
#include "scene/metrics.h"

namespace microsim {

class SimSession {
 public:
  explicit SimSession(const SimOptions& opts);
  ~SimSession();
  SimSession(const SimSession&) = delete;
  SimSession& operator=(const SimSession&) = delete;

  void build();
  void start();
  bool onFrame();
  void apply(const ControlCommand& c, double session_s);
  SimResult harvest();

  RenderLoop& render() noexcept { return *render_; }

 private:
  const Scenario& sc() const noexcept { return res_.scenario; }
  double sessionSeconds() const;
  // build()
  void loadScene();
  void openDevices();
  void makeHaptic();
  void makeRecording();
  void makeField();
  void makeRender();
  void makeSound();
  // onFrame()
  void takeInputs(double s);
  void followScript();
  double vesselDistanceMm();
  void updateConsole(double s, double near_mm);
  void reportProgress(double s);
  // harvest()
  void stopThreads();
  void harvestScore();
  void harvestRecording();
  void harvestViews();

  const SimOptions& o_;
  SimResult res_;
  std::optional<ConfineToOthers> confine_;
  std::optional<BranchPoint> branch_;
  TissueTable tissues_;
  std::string tf_path_;
  std::optional<Llo> haptic_llo_, render_llo_, reset_llo_;
  LabelCounts initial_{};
  double voxel_mm3_ = 1.0;

  MouseInput mouse_;
  std::unique_ptr<Probe> probe_;
  SimProbe* sim_ = nullptr;        // the probe before the panel wrapped it, when scripted
  ReplayProbe* replay_ = nullptr;  // or when it replays a recording's motion
  std::unique_ptr<MicroscopePedals> pedals_;

  SceneBuffer buffer_;
  HapticConfig hc_;
  std::unique_ptr<HapticLoop> haptic_;
  HapticSinks sinks_;  // given to the haptic loop at start()
  std::unique_ptr<BlackBoxDumper> dumper_;
  std::unique_ptr<MetricsAccumulator> metrics_;
  SessionControl own_control_;
  SessionControl* control_ = &own_control_;
  std::unique_ptr<SessionTickRing> record_ring_;
  std::unique_ptr<SessionWriter> writer_;
  std::unique_ptr<Recorder> recorder_;
  std::unique_ptr<FieldLoop> field_;
  SpscRing<LiveSnapshot> live_ring_{256};

  ControlQueue own_queue_;
  ControlQueue* queue_ = &own_queue_;
  RenderLoopConfig rc_;
  SessionUiConfig uc_;
  std::unique_ptr<SessionUi> ui_;
  uint32_t critical_mask_ = 0;  // labelBit of each critical tissue the scan holds
  std::unique_ptr<RenderLoop> render_;
  LatestValue<SoundParams> sound_params_;
  LatestValue<double> vessel_mm_;
  std::unique_ptr<SoundThread> sound_;

  // What the frames keep between them.
  std::chrono::steady_clock::time_point t0_;  // the session's start: when the haptic loop started
  bool started_ = false;
  LiveFigures live_;
  double last_report_s_ = -1.0, last_health_s_ = -1.0;
  uint64_t frames_at_health_ = 0;
  std::string shot_dir_;
  int shots_ = 0;
  uint8_t tool_in_hand_ = 0;
  FrameView fv_;
  std::vector<LiveSnapshot> snaps_;
  LiveSnapshot last_snap_;
  SessionHealth health_;
};

}  // namespace microsim

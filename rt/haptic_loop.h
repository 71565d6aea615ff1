#pragma once
// The 1 kHz haptic thread: probe I/O, proxy contact and force, cutting that edits the
// haptic thread's own LLO, and publication to the scene buffer. After start() its
// loop never blocks (except in the period sleep), never allocates, never takes a lock
// and bounds every call it makes. A device fault puts the probe in its safe state
// (zero force) in the same tick, and is counted and published; the loop keeps going
// and leaves the safe state when the device reports again (force ramps back in).
#include <array>
#include <atomic>
#include <functional>
#include <thread>

#include "devices/latest_value.h"
#include "devices/probe.h"
#include "rt/blackbox.h"
#include "rt/histogram.h"
#include "rt/periodic.h"
#include "rt/realtime.h"
#include "rt/thread_usage.h"
#include "rt/scene_buffer.h"
#include "rt/session_tick.h"
#include "rt/sound_params.h"
#include "rt/spsc_ring.h"
#include "scene/cutting.h"
#include "scene/instruments/drill_motor.h"
#include "scene/instruments/grasp.h"
#include "scene/instruments/instrument.h"
#include "scene/instruments/shape_contact.h"
#include "scene/instruments/wear.h"
#include "scene/metrics.h"

namespace microsim {

struct HapticConfig {
  int64_t period_ns = 1000000;     // 1 kHz
  int64_t spin_ns = 0;             // spin the last part of each wait
  RealtimeSettings realtime;
  // The instruments on the tray (scene/instruments/instrument.h): TickInput::tool picks one.
  std::array<InstrumentSpec, kMaxTrayTools> instruments{};
  int tools = 1;
  // The shaft's direction, from the tip towards the handle, for a device that reports no
  // orientation (the identity): the microscope's axis (towards its eye). A device that
  // reports one holds the shaft along its own +z.
  glm::dvec3 tool_axis{0.0, 0.0, 1.0};
  // When tissue gives way under the tool (it removed material in the last 50 ms), the
  // force falls no faster than this [N/s]: bone breaking through does not kick.
  double force_fall_n_per_s = 20.0;
  size_t worn_bricks = 8192;       // room for bricks with partly worn voxels (MaterialField)
  size_t blackbox_ticks = 10000;   // the black box keeps the last 10 s
  int no_data_timeout_ticks = 50;  // this many ticks without a report is a timeout fault
  int force_ramp_ticks = 100;      // after a fault clears, force returns over this many ticks
  glm::dvec3 device_offset_mm{0.0};  // scene = device * scale + offset (+ what the clutch moved)
  double device_scale = 1.0;
  // Take over (a session continued from a replay): the tool starts here, not where the
  // device is; the first report sets the offset as closing the clutch would.
  bool has_start_tool = false;
  glm::dvec3 start_tool_mm{0.0};
  // The operating field (scene/fluid/): every this many ticks a kField record goes to the
  // scene buffer's field ring, with the tool tip, its pedal and the irrigation; 0: none.
  int field_step_ticks = 0;
};

struct HapticStats {
  Histogram period_error_us{20000}, work_us{20000}, io_us{20000};
  uint64_t ticks = 0, overruns = 0;
  uint64_t edits_made = 0, cuts_paused_ring_full = 0;
  uint64_t edits_pool_full = 0;  // cut records the pools could not hold in full: part of a cut lost
  uint64_t edits_unsent = 0;     // records made but not taken by the scene buffer: lost to the render side
  std::array<uint64_t, kIoStatusCount> fault_ticks{};     // per IoStatus: ticks spent in that fault
  std::array<uint64_t, kIoStatusCount> fault_episodes{};  // per IoStatus: times entered
  uint64_t allocations_after_start = 0;
  bool pool_full = false;
  RealtimeReport realtime;
  ThreadUsage usage;  // the haptic thread's faults and context switches over its loop
  LateTicks late;     // its late ticks by cause
  RemovalCounts removed;
  // Passivity observer (Hannaford and Ryu, 2002): the energy the device has put into the
  // virtual environment, the sum of -F . v dt [J]. A passive contact never lets it fall
  // much below zero; the drill's vibration is the one active part.
  double passivity_j = 0.0, passivity_min_j = 0.0;
};

// What a tick takes from outside the step: its time, the device's report as read,
// and the switches other threads set. A recording keeps it (SessionTick), so that a
// replay runs the same steps on the same inputs and ends bit for bit where the
// session did.
struct TickInput {
  int64_t now_ns = 0, dt_ns = 0, period_error_ns = 0;
  IoStatus read_status = IoStatus::kNoData;
  ProbeState reading;      // valid when read_status is kOk
  bool paused = false;     // console: the probe held safe, no contact, no cut
  bool cut_enabled = true;
  bool edit_room = true;   // the edit ring had room (a cut is never made that cannot be sent)
  bool reset = false;      // console: put the scene back to the session's start first (resetFrom)
  uint8_t tool = 0;        // the instrument in hand (HapticConfig's tools; T changes it)
  bool irrigate = false;   // console: the rinse runs (as the irrigation pedal, kButtonIrrigate, does)
};

// What the console shows of the running session, from the haptic thread (plain data).
struct LiveSnapshot {
  double time_s = 0.0;             // the session's time
  double force_n = 0.0;            // magnitude commanded
  double tool_mm[3] = {};          // the tool tip (proxy), scene frame
  uint8_t tissue = 0;              // in contact (0: none)
  bool safe = false, paused = false, clutch = false, cut_button = false, in_fault = false;
  uint8_t fault = 0;               // IoStatus of the fault in force
  uint64_t ticks = 0, overruns = 0, fault_episodes = 0, edits = 0;
  uint32_t resets = 0;
  uint8_t tool = 0;                // the instrument in hand
  double drill_rpm = 0.0;          // the drill's speed (0: not a drill, or stopped)
  bool stalled = false;            // the drill stalled under too much force
  SessionMetrics metrics;          // the whole session so far (since the last reset for removal)
};

// Where the haptic thread puts each tick for the recorder (rt/record/recorder.h).
using SessionTickRing = SpscRing<SessionTick>;

class HapticLoop {
 public:
  HapticLoop(Probe& probe, Llo& llo, const TissueTable& tissues, SceneBuffer& buffer, HapticConfig cfg);
  ~HapticLoop();
  HapticLoop(const HapticLoop&) = delete;
  HapticLoop& operator=(const HapticLoop&) = delete;

  // Starts the thread (setup: may allocate). stop() joins it.
  void start();
  void stop();
  bool running() const noexcept { return running_.load(std::memory_order_acquire); }

  // One tick at time now_ns, dt_ns after the previous one, period_error_ns after its
  // deadline (the thread calls this; tests may call it directly).
  void tick(int64_t now_ns, int64_t dt_ns, int64_t period_error_ns = 0) noexcept;
  // The tick's work on given inputs: what tick() does after reading the probe and the
  // switches, and what a replay calls with a recording's inputs. Fills *out (when
  // given) with the tick as a recording keeps it. Haptic (or replay) thread; noexcept,
  // no allocation. session_start_ns is subtracted from now_ns in *out.
  void step(const TickInput& in, int64_t io_ns = 0, SessionTick* out = nullptr) noexcept;
  // Before start(): every tick also goes to this ring (the recorder drains it). When it
  // is full the tick is dropped from the recording and counted; nothing else changes.
  void recordInto(SessionTickRing* ring, int64_t session_start_ns) noexcept {
    record_ = ring;
    session_start_ns_ = session_start_ns;
  }
  uint64_t recordDropped() const noexcept { return record_dropped_.load(std::memory_order_relaxed); }
  // Before start(): every tick also feeds these metrics (scene/metrics.h), read after stop().
  void measureInto(MetricsAccumulator* metrics) noexcept { metrics_ = metrics; }
  // Before start(): what a reset puts the LLO back to (a copy of it as the session
  // began, llo.sameShape(*snapshot)); without one, requestReset() does nothing.
  void resetFrom(const Llo* snapshot) noexcept { reset_source_ = snapshot; }
  // Reset (console, any thread): at the next tick with room in the edit ring, the LLO
  // goes back to the snapshot (one memcpy: that tick runs long, with zero force), the
  // removal counts and the metrics' removal start again, a kReset record goes to the
  // render side, and the force ramps back in. False when no snapshot was given.
  bool requestReset() noexcept {
    if (!reset_source_) return false;
    reset_requests_.fetch_add(1, std::memory_order_relaxed);
    return true;
  }
  uint32_t resetsDone() const noexcept { return resets_done_live_.load(std::memory_order_relaxed); }
  // Cut records the haptic side's pools could not hold in full, so far; any thread.
  uint64_t editsLostLive() const noexcept { return edits_lost_live_.load(std::memory_order_relaxed); }
  // Before start(): about every `every_ticks` ticks the loop pushes a LiveSnapshot here
  // for the console (dropped when the ring is full).
  void publishLiveInto(SpscRing<LiveSnapshot>* ring, int every_ticks = 20) noexcept {
    live_ = ring;
    live_every_ = std::max(1, every_ticks);
  }

  // Before start(): each tick publishes what the instruments sound like here (wait-free:
  // the audio thread reads the newest, rt/audio/sound_thread.h).
  // session_start_ns: the monotonicNs() the session's time counts from.
  void publishSoundInto(LatestValue<SoundParams>* sound, int64_t session_start_ns) noexcept {
    sound_ = sound;
    sound_start_ns_ = session_start_ns;
  }
  // Before start(): the operating field's share of the aspirator's mouth in fluid (the
  // field thread's, rt/field_loop.h), read wait-free each tick into the sound.
  void soundFluidFrom(LatestValue<double>* fluid) noexcept { sound_fluid_ = fluid; }

  // Safe to read after stop(), or from the haptic thread itself.
  const HapticStats& stats() const noexcept { return stats_; }
  BlackBox& blackbox() noexcept { return blackbox_; }
  // Live counters, any thread.
  uint64_t ticksLive() const noexcept { return ticks_live_.load(std::memory_order_relaxed); }
  // The period error's q-quantile so far [µs], read while the loop runs (the
  // histogram is single-writer atomic); reads 40,000 counters, so call it rarely.
  double periodErrorQuantileLive(double q) const noexcept { return stats_.period_error_us.quantile(q); }
  void setCutEnabled(bool on) noexcept { cut_enabled_.store(on, std::memory_order_relaxed); }
  // Pause (console, any thread): from the next tick the probe is held in its safe
  // state, the tool neither touches nor cuts; on resume the force ramps back in.
  void setPaused(bool on) noexcept { paused_.store(on, std::memory_order_relaxed); }
  bool paused() const noexcept { return paused_.load(std::memory_order_relaxed); }
  // The instrument in hand (console, any thread): from the next tick it touches and
  // cuts with that instrument's shape and law. Values past HapticConfig::tools are ignored.
  void setTool(uint8_t tool) noexcept { tool_.store(tool, std::memory_order_relaxed); }
  // Irrigation from the console (any thread): the rinse runs from the next tick while on.
  void setIrrigating(bool on) noexcept { irrigating_.store(on, std::memory_order_relaxed); }
  bool irrigating() const noexcept { return irrigating_.load(std::memory_order_relaxed); }

 private:
  void run();
  // The steps of a tick, in order (haptic thread; noexcept, no allocation).
  IoStatus applyReading(const TickInput& in) noexcept;  // timeouts, maps to the scene, applies the clutch
  bool updateSafety(IoStatus st, bool paused) noexcept;  // safe state on a fault or a pause; true when a fault began
  bool cut(const ContactResult& c, const TickInput& in, CutRecord& sent) noexcept;  // true: a record was sent
  void sendFieldStep(const TickInput& in, bool switch_on) noexcept;  // every field_step_ticks: a kField record
  glm::dvec3 shapeForce(const ContactResult& c, const TickInput& in, bool switch_on) noexcept;  // vibration, give-way limit
  void takeUp(uint8_t tool) noexcept;  // the shape of the instrument in hand
  glm::dvec3 toolAxis() const noexcept;  // the shaft's direction, tip to handle
  ToolState publishTool(const ContactResult& c, const glm::dvec3& force_n, int64_t now_ns, uint8_t tool) noexcept;
  Probe& probe_;
  Llo& llo_;
  const TissueTable& tissues_;
  SceneBuffer& buffer_;
  HapticConfig cfg_;
  ShapeContact contact_;
  MaterialField material_;
  DrillMotor motor_;
  Grasp grasp_;                    // the forceps' hold on tissue
  uint8_t tool_in_hand_ = 0;
  int give_way_ticks_ = 0;         // ticks left in which tissue has just given way
  bool falling_ = false;           // the force is being ramped down after tissue gave way
  glm::dvec3 ease_point_{0.0}, ease_normal_{0.0};  // the last contact's proxy and outward normal [mm]
  double ease_k_ = 0.0;            // its force per mm of penetration [N/mm] (0: none to ease from)
  bool ease_rigid_ = false;        // bone bore it (the tip's tissue, or the shaft)
  glm::dvec3 last_force_{0.0};     // the force commanded last tick (before the ramp)
  BlackBox blackbox_;
  HapticStats stats_;
  ProbeState state_;
  bool have_state_ = false, safe_ = true, in_fault_ = false;
  // Clutch: held since the last tick; the tool's place when it closed; what it has
  // moved the device-to-scene mapping by; the last contact's proxy (the tool drawn).
  bool clutched_ = false;
  glm::dvec3 clutch_anchor_mm_{0.0}, clutch_offset_mm_{0.0}, last_proxy_mm_{0.0};
  int no_data_ticks_ = 0, since_recovery_ = 0;
  uint32_t cut_sequence_ = 0;
  uint8_t last_fault_ = 0;
  std::atomic<bool> running_{false}, stop_{false}, cut_enabled_{true}, paused_{false}, irrigating_{false};
  std::atomic<uint8_t> tool_{0};
  const InstrumentSpec& instrument(uint8_t tool) const noexcept {
    return cfg_.instruments[tool < cfg_.tools ? tool : 0];
  }
  SessionTickRing* record_ = nullptr;
  MetricsAccumulator* metrics_ = nullptr;
  void reset(const TickInput& in) noexcept;
  void publishLive(const glm::dvec3& force, const ContactResult& c, const TickInput& in) noexcept;
  void publishSound(const glm::dvec3& force, const ContactResult& c, const TickInput& in, bool switch_on) noexcept;
  LatestValue<SoundParams>* sound_ = nullptr;
  int64_t sound_start_ns_ = 0;
  LatestValue<double>* sound_fluid_ = nullptr;
  double fluid_last_ = 0.0;
  const Llo* reset_source_ = nullptr;
  std::atomic<uint32_t> reset_requests_{0}, resets_done_live_{0};
  uint32_t resets_done_ = 0;
  SpscRing<LiveSnapshot>* live_ = nullptr;
  std::atomic<uint64_t> edits_lost_live_{0};
  int live_every_ = 20;
  uint64_t overruns_live_ = 0;
  int64_t session_start_ns_ = 0;
  std::atomic<uint64_t> record_dropped_{0};
  std::atomic<uint64_t> ticks_live_{0};
  std::thread thread_;
};

// What the bare loop's thread was granted, and what the kernel counted against it.
struct BareLoopInfo {
  RealtimeReport realtime;
  ThreadUsage usage;
  LateTicks late;
};

// The machine's own baseline: the same clock and scheduler settings, no work.
// Runs on a new thread for `seconds` and returns its period-error histogram [µs].
// The calling thread waits, calling on_progress(seconds so far) about ten times a
// second when it is given.
Histogram runBareLoop(double seconds, int64_t period_ns, int64_t spin_ns, const RealtimeSettings& rt,
                      BareLoopInfo* info = nullptr, const std::function<void(double)>& on_progress = {});

}  // namespace microsim

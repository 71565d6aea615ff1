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

#include "devices/lockfree/latest_value.h"
#include "devices/probe.h"
#include "rt/blackbox.h"
#include "rt/histogram.h"
#include "rt/periodic.h"
#include "rt/realtime.h"
#include "rt/thread_usage.h"
#include "rt/scene_buffer.h"
#include "rt/session_tick.h"
#include "rt/tick_outcome.h"
#include "rt/live_snapshot.h"
#include "rt/sound_params.h"
#include "devices/lockfree/spsc_ring.h"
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

// Where the haptic thread puts each tick for the recorder (rt/record/recorder.h).
using SessionTickRing = SpscRing<SessionTick>;

// Where a loop's ticks go, and what it reads besides the probe. Each pointer may be
// null: that sink is off. Times are monotonicNs().
struct HapticSinks {
  int64_t session_start_ns = 0;  // the session's time counts from here (recording, metrics, console); 0: start()'s call
  SessionTickRing* record = nullptr;  // every tick, for the recorder; when full the tick is dropped from it and counted
  MetricsAccumulator* metrics = nullptr;  // every tick feeds these metrics (scene/metrics.h), read after stop()
  const Llo* reset_from = nullptr;  // what a reset puts the LLO back to (llo.sameShape); none: requestReset() does nothing
  SpscRing<LiveSnapshot>* live = nullptr;  // about every live_every_ticks a snapshot for the console (dropped when full)
  int live_every_ticks = 20;
  // Each tick, what the instruments sound like here (wait-free: the audio thread reads
  // the newest, rt/audio/sound_thread.h), on a clock from sound_start_ns (0: start()'s call).
  LatestValue<SoundParams>* sound = nullptr;
  int64_t sound_start_ns = 0;
  LatestValue<double>* sound_fluid = nullptr;  // the field's share of the aspirator's mouth in fluid (rt/field_loop.h)
};

class HapticLoop {
 public:
  HapticLoop(Probe& probe, Llo& llo, const TissueTable& tissues, SceneBuffer& buffer, HapticConfig cfg);
  ~HapticLoop();
  HapticLoop(const HapticLoop&) = delete;
  HapticLoop& operator=(const HapticLoop&) = delete;

  // Configure, then activate: the sinks are given once, before the first tick, to
  // start() for the loop's own thread or to connect() for a loop another thread steps
  // (a replay). Setup (main thread); throws std::logic_error once the loop has run or
  // stepped, so that no sink changes under a running loop.
  void connect(const HapticSinks& sinks);
  // Starts the thread with the sinks connected (none: start(HapticSinks{})), and
  // returns once it runs. Setup: may allocate. stop() joins it.
  void start(const HapticSinks& sinks) {
    connect(sinks);
    start();
  }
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
  uint64_t recordDropped() const noexcept { return record_dropped_.load(std::memory_order_relaxed); }
  // Reset (console, any thread): at the next tick with room in the edit ring, the LLO
  // goes back to the snapshot (one memcpy: that tick runs long, with zero force), the
  // removal counts and the metrics' removal start again, a kReset record goes to the
  // render side, and the force ramps back in. False when no snapshot was given.
  bool requestReset() noexcept {
    if (!sinks_.reset_from) return false;
    reset_requests_.fetch_add(1, std::memory_order_relaxed);
    return true;
  }
  uint32_t resetsDone() const noexcept { return resets_done_live_.load(std::memory_order_relaxed); }
  // Cut records the haptic side's pools could not hold in full, so far; any thread.
  uint64_t editsLostLive() const noexcept { return edits_lost_live_.load(std::memory_order_relaxed); }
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
  void reset(const TickInput& in) noexcept;
  void publishLive(const TickOutcome& t) noexcept;
  void fillOutcome(TickOutcome& t, const ContactResult& c) const noexcept;
  HapticSinks sinks_;
  void publishSound(const glm::dvec3& force, const ContactResult& c, const TickInput& in, bool switch_on) noexcept;
  double fluid_last_ = 0.0;
  std::atomic<uint32_t> reset_requests_{0}, resets_done_live_{0};
  uint32_t resets_done_ = 0;
  std::atomic<uint64_t> edits_lost_live_{0};
  uint64_t overruns_live_ = 0;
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

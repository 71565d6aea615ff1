#pragma once
// The simulated probe: a first-class device chosen from config, driven by a scripted
// trajectory (config/probe/*.json), deterministic for a given script and start time,
// with optional injected latency, jitter, dropped reports and disconnects.
//
// Script:
//   { "loop": false,
//     "waypoints": [ {"position_mm": [x, y, z], "speed_mm_s": 20, "cut": false, "dwell_s": 0, "tool": 1}, ... ],
//     "faults": { "latency_ticks": 0, "jitter_mm": 0.0, "drop_probability": 0.0,
//                 "disconnects": [[start_s, duration_s], ...], "seed": 1 },
//     "max_force_n": 8.0, "max_stiffness_n_per_mm": 3.0,
//     "hand": {"mass_kg": 0.2, "stiffness_n_per_mm": 0.5, "damping_n_s_per_mm": 0.005} }
// The probe moves from each waypoint to the next at the next one's speed, dwelling
// `dwell_s` on arrival; `cut` holds the cut button while travelling towards and
// dwelling at that waypoint; `tool` takes up that instrument of the scenario's tray on
// the way there (the simulator changes it as the T key does, and the recording keeps
// it). Positions are in the scene frame [mm].
//
// Without "hand" the probe is where the script says, whatever force it is sent (an
// open loop). With it the script moves a hand, and the handle follows it through a
// fingertip grip: a mass on a spring and damper to the scripted point, pushed by the
// force the loop renders (clamped to max_force_n). So a waypoint inside bone presses
// with the grip's force, the tool advances as the drill removes, and a test sees the
// closed loop: an unstable contact shows as oscillation.
#include <string>
#include <string_view>
#include <vector>

#include "devices/lockfree/latest_value.h"
#include "devices/probe.h"

namespace microsim {

struct ProbeScript {
  struct Waypoint {
    glm::dvec3 position_mm{0.0};
    double speed_mm_s = 20.0;
    bool cut = false;
    bool irrigate = false;  // the irrigation pedal held on the way here
    double dwell_s = 0.0;
    int tool = -1;  // take up this instrument of the tray on the way here (-1: keep the one in hand)
  };
  std::vector<Waypoint> waypoints;
  bool loop = false;
  int latency_ticks = 0;
  double jitter_mm = 0.0;
  double drop_probability = 0.0;
  std::vector<std::pair<double, double>> disconnects;  // [start_s, duration_s]
  uint32_t seed = 1;
  double max_force_n = 8.0;
  double max_stiffness_n_per_mm = 3.0;
  struct Hand {
    bool on = false;
    double mass_kg = 0.2;               // the handle and fingertips moved
    double stiffness_n_per_mm = 0.5;    // the grip's spring to the scripted point
    double damping_n_s_per_mm = 0.005;  // the grip's damper
  } hand;
  double duration_s() const noexcept;

  // Throws InputError naming the source and field.
  static ProbeScript parse(std::string_view json, const std::string& source);
  static ProbeScript load(const std::string& path);
};

// Where a steering hand holds the simulated handle (SimProbe::steer): the bench's
// integrator (rt/bench/) in place of the script's waypoints. The hand's spring and
// damper pull the handle towards position_mm at velocity_mm_s; 0 stiffness lets go.
// load_n: a weight hung on the handle (a known mass for the force scale) [N].
struct SimHandTarget {
  glm::dvec3 position_mm{0.0}, velocity_mm_s{0.0};
  double grip_n_per_mm = 0.5, damping_n_s_per_mm = 0.005;
  glm::dvec3 load_n{0.0};
  uint32_t buttons = 0;
};

class SimProbe final : public Probe {
 public:
  explicit SimProbe(ProbeScript script);
  void open() override;
  const ProbeCapabilities& capabilities() const noexcept override { return caps_; }
  IoStatus read(ProbeState& out, int64_t now_ns) noexcept override;
  IoStatus write(const ProbeCommand& cmd) noexcept override;
  void setSafe() noexcept override;
  const ProbeScript& script() const noexcept { return script_; }
  // Setup, before open(): from now on the hand follows `target` (written by the
  // steering thread, read here on the probe's thread), not the waypoints; the script
  // may then have none. Its hand block gives the handle's mass; the workspace is the
  // steering hand's reach. nullptr: the script.
  void steer(LatestValue<SimHandTarget>* target, glm::dvec3 workspace_min_mm, glm::dvec3 workspace_max_mm) noexcept {
    steer_ = target;
    caps_.workspace_min_mm = workspace_min_mm;
    caps_.workspace_max_mm = workspace_max_mm;
  }

  // Where the script puts the probe at t seconds after start (no faults applied).
  ProbeState scripted(double t_s) const noexcept;
  glm::dvec3 lastForce() const noexcept { return last_force_; }
  bool finished(int64_t now_ns) const noexcept;
  // The instrument the script has in hand at now_ns (the last "tool" given up to the
  // waypoint it moves towards), or -1 when it has named none yet. Any thread.
  int scriptedTool(int64_t now_ns) const noexcept;

 private:
  ProbeScript script_;
  ProbeCapabilities caps_;
  std::vector<double> arrive_s_, leave_s_;  // per waypoint
  int64_t start_ns_ = -1;
  uint64_t reads_ = 0, sequence_ = 0;
  glm::dvec3 last_force_{0.0};
  // The hand: the handle's state, integrated at each read from the force last written.
  glm::dvec3 hand_mm_{0.0}, hand_mm_s_{0.0};
  int64_t hand_ns_ = -1;
  LatestValue<SimHandTarget>* steer_ = nullptr;
  SimHandTarget steered_;
  void followHand(ProbeState& s, int64_t now_ns) noexcept;
  // Latency: a small ring of past states (allocated at open).
  std::vector<ProbeState> history_;
};

}  // namespace microsim

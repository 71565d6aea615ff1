#pragma once
// The probe device interface: a lifecycle split between setup and the haptic loop.
//
//   open()            setup thread; may allocate, block and throw DeviceError.
//   read() / write()  haptic thread at 1 kHz; noexcept, allocation-free, bounded in
//                     time, never block; they return an IoStatus instead of throwing.
//   setSafe()         any time; commands zero force at once.
//
// Units: positions in mm in the device frame (mapped to the scene by the simulator),
// velocities in mm/s, forces in N, stiffness in N/mm.
#include <cstddef>
#include <cstdint>
#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <stdexcept>
#include <string>

#include "devices/clock.h"

namespace microsim {

class DeviceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum ProbeButton : uint32_t {
  kButtonCut = 1u << 0,     // tool active: cutting
  kButtonClutch = 1u << 1,  // clutch: move the device without moving the tool
  kButtonIrrigate = 1u << 2,  // the irrigation pedal: rinse runs at the tip (scene/fluid/)
};

struct ProbeState {
  glm::dvec3 position_mm{0.0};
  glm::dquat orientation{1.0, 0.0, 0.0, 0.0};
  glm::dvec3 velocity_mm_s{0.0};
  uint32_t buttons = 0;
  uint64_t sequence = 0;  // increases with every new report from the device
};

struct ProbeCommand {
  glm::dvec3 force_n{0.0};
};

struct ProbeCapabilities {
  std::string name;
  glm::dvec3 workspace_min_mm{-50.0};
  glm::dvec3 workspace_max_mm{50.0};
  double max_force_n = 0.0;               // 0: no force output
  double max_stiffness_n_per_mm = 0.0;
  bool has_force() const noexcept { return max_force_n > 0.0; }
};

enum class IoStatus : uint8_t {
  kOk = 0,        // a new report was read / the command was sent
  kNoData,        // no new report this tick: the last state holds
  kDisconnected,  // the device is gone (it may come back)
  kTimeout,       // the device stopped answering in time
  kMalformed,     // a report failed its checks and was dropped
  kDeviceFault,   // the device reports a fault of its own (amplifier, over-temperature)
};
inline constexpr size_t kIoStatusCount = 6;
const char* ioStatusName(IoStatus s) noexcept;

class Probe {
 public:
  virtual ~Probe() = default;
  virtual void open() = 0;
  virtual const ProbeCapabilities& capabilities() const noexcept = 0;
  // now_ns: monotonicNs() (devices/clock.h) of this tick [ns].
  [[nodiscard]] virtual IoStatus read(ProbeState& out, int64_t now_ns) noexcept = 0;
  [[nodiscard]] virtual IoStatus write(const ProbeCommand& cmd) noexcept = 0;
  virtual void setSafe() noexcept = 0;
  // Setup time, before open(): the SCHED_FIFO priority (1..99) of the backend's own
  // device thread, 0 for the default scheduling (devices/device_thread.h). A backend
  // without a thread ignores it; a wrapper passes it on. Refused by the system, the
  // thread runs as it would have; deviceThreadRealtime() says which.
  virtual void setDeviceThreadPriority(int fifo_priority) noexcept { (void)fifo_priority; }
  // Whether the device thread runs at that priority (false before open(), or without one).
  virtual bool deviceThreadRealtime() const noexcept { return false; }
};


// Clamps a force to the device's limit (magnitude), keeping its direction. NaN or
// infinite components give zero force.
glm::dvec3 clampForce(glm::dvec3 f, double max_force_n) noexcept;

}  // namespace microsim

#pragma once
// Which CPUs the simulator's threads run on. On a machine with two or more CPUs the
// haptic thread gets one to itself and everything else (the render thread, Mesa's
// llvmpipe workers, device threads) is confined to the rest, so that a frame's
// rasterisation never shares the haptic thread's core. Setup time, main thread.
#include <cstddef>
#include <string>
#include <vector>

namespace microsim {

struct CpuPlan {
  int haptic_cpu = -1;     // -1: not pinned
  std::vector<int> others; // where every other thread may run; empty: anywhere
};

// The CPUs the calling thread may run on now (sched_getaffinity), ascending.
std::vector<int> allowedCpus();

// spec: "auto" (pin when at least kAutoPinCpus CPUs are allowed: the haptic thread
// on the highest, the others on the rest), "off" (no pinning), or a CPU number from
// allowedCpus(). Throws InputError("--haptic-cpu", ...) for anything else.
//
// Why four: on the 2-vCPU VMs this project is measured on, pinning the haptic thread
// to one vCPU and everything else to the other left the period error's tail where it
// was (p99.9 under load 449-1564 µs pinned, 641-1158 µs not; docs/BENCHMARKS.md): the
// late ticks are wake-ups the hypervisor delays, which no guest mask avoids, while
// rendering loses half its CPUs. With four or more a core of its own costs little.
inline constexpr size_t kAutoPinCpus = 4;
CpuPlan planCpus(const std::string& spec, const std::vector<int>& allowed);

// Confines the calling thread to plan.others for the life of the guard, so that the
// threads it starts meanwhile inherit that mask; puts the old mask back at the end.
// Does nothing for a plan without others. Allocates at construction only.
class ConfineToOthers {
 public:
  explicit ConfineToOthers(const CpuPlan& plan);
  ~ConfineToOthers();
  ConfineToOthers(const ConfineToOthers&) = delete;
  ConfineToOthers& operator=(const ConfineToOthers&) = delete;
  bool confined() const noexcept { return confined_; }

 private:
  std::vector<int> before_;
  bool confined_ = false;
};

}  // namespace microsim

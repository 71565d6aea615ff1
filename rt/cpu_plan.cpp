#include "rt/cpu_plan.h"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <charconv>

#include "scene/error.h"

namespace microsim {
namespace {

bool setMask(const std::vector<int>& cpus) {
  cpu_set_t set;
  CPU_ZERO(&set);
  for (int c : cpus) CPU_SET(c, &set);
  return pthread_setaffinity_np(pthread_self(), sizeof(set), &set) == 0;
}

std::string list(const std::vector<int>& cpus) {
  std::string s;
  for (int c : cpus) s += (s.empty() ? "" : ",") + std::to_string(c);
  return s;
}

}  // namespace

std::vector<int> allowedCpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  std::vector<int> out;
  if (pthread_getaffinity_np(pthread_self(), sizeof(set), &set) != 0) return out;
  for (int c = 0; c < CPU_SETSIZE; ++c)
    if (CPU_ISSET(c, &set)) out.push_back(c);
  return out;
}

CpuPlan planCpus(const std::string& spec, const std::vector<int>& allowed) {
  CpuPlan p;
  if (spec == "off") return p;
  int cpu = -1;
  if (spec == "auto") {
    if (allowed.size() < kAutoPinCpus) return p;
    cpu = allowed.back();
  } else {
    const auto [end, ec] = std::from_chars(spec.data(), spec.data() + spec.size(), cpu);
    if (ec != std::errc() || end != spec.data() + spec.size())
      throw InputError("--haptic-cpu", "'" + spec + "' is not auto, off or a CPU number");
    if (std::find(allowed.begin(), allowed.end(), cpu) == allowed.end())
      throw InputError("--haptic-cpu", "CPU " + spec + " is not one this process may use (" + list(allowed) + ")");
  }
  p.haptic_cpu = cpu;
  for (int c : allowed)
    if (c != cpu) p.others.push_back(c);
  return p;
}

ConfineToOthers::ConfineToOthers(const CpuPlan& plan) {
  if (plan.others.empty()) return;
  before_ = allowedCpus();
  confined_ = setMask(plan.others);
}

ConfineToOthers::~ConfineToOthers() {
  if (confined_) setMask(before_);
}

}  // namespace microsim

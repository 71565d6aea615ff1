#include "rt/sim/blackbox_dump.h"

#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

namespace microsim {
namespace {

// The box SIGUSR1 asks to dump. The handler only loads this pointer and sets the box's
// request flag: two lock-free atomic operations, which a signal handler may do.
std::atomic<BlackBox*> g_signal_box{nullptr};
static_assert(std::atomic<BlackBox*>::is_always_lock_free);
struct sigaction g_previous {};

extern "C" void onDumpSignal(int) {
  if (BlackBox* b = g_signal_box.load(std::memory_order_acquire)) b->requestDump();
}

const char* reasonName(FreezeReason r) {
  switch (r) {
    case FreezeReason::kDeviceFault: return "device-fault";
    case FreezeReason::kRequest: return "request";
    case FreezeReason::kNone: break;
  }
  return "unknown";
}

}  // namespace

BlackBoxDumper::BlackBoxDumper(BlackBox& box, std::string dir, std::function<void(const std::string&)> report)
    : box_(box), dir_(dir.empty() ? "." : std::move(dir)), report_(std::move(report)) {
  snapshot_.reserve(box.capacity());
}

void BlackBoxDumper::listenForSignal() {
  if (listening_) return;
  BlackBox* expected = nullptr;
  if (!g_signal_box.compare_exchange_strong(expected, &box_)) throw std::logic_error("another black box listens for SIGUSR1");
  struct sigaction sa {};
  sa.sa_handler = onDumpSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGUSR1, &sa, &g_previous);
  listening_ = true;
}

BlackBoxDumper::~BlackBoxDumper() {
  if (!listening_) return;
  sigaction(SIGUSR1, &g_previous, nullptr);
  g_signal_box.store(nullptr, std::memory_order_release);
}

std::string BlackBoxDumper::poll() {
  if (!box_.frozen()) return {};
  const FreezeReason why = box_.reason();
  box_.takeSnapshot(snapshot_);  // thaws: the next fault or request freezes it again
  std::filesystem::create_directories(dir_);
  char name[64];
  std::snprintf(name, sizeof name, "blackbox-%03zu-%s.csv", files_.size() + 1, reasonName(why));
  const std::string path = (std::filesystem::path(dir_) / name).string();
  BlackBox::writeCsv(path, snapshot_);
  files_.push_back(path);
  if (report_) {
    char line[160];
    std::snprintf(line, sizeof line, "black box: %zu ticks (the last %.1f s) written to ", snapshot_.size(),
                  double(snapshot_.size()) * 1e-3);
    report_(line + path + " (" + (why == FreezeReason::kDeviceFault ? "device fault" : "on request") + ")");
  }
  return path;
}

}  // namespace microsim

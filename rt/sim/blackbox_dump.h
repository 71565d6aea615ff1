#pragma once
// Writes the haptic black box to disk whenever it has frozen: at the start of a device
// fault, on the window's B key, or on SIGUSR1 (`kill -USR1 PID`). Main thread, once
// per render frame: copies the frozen ring, writes DIR/blackbox-NNN-REASON.csv (the
// columns of BlackBox::writeCsv, docs/INTEGRATING.md) and thaws the ring, which
// re-arms it. Allocates and writes files; the haptic thread never waits for it.
#include <functional>
#include <string>
#include <vector>

#include "rt/blackbox.h"

namespace microsim {

class BlackBoxDumper {
 public:
  // `report` is told of each file written ("black box: 10000 ticks (the last 10.0 s)
  // written to PATH (device fault)"). Creates `dir` when it first writes.
  BlackBoxDumper(BlackBox& box, std::string dir, std::function<void(const std::string&)> report);
  // Installs the SIGUSR1 handler for this dumper's box; the destructor restores the
  // previous handler. One dumper at a time may listen.
  void listenForSignal();
  ~BlackBoxDumper();
  BlackBoxDumper(const BlackBoxDumper&) = delete;
  BlackBoxDumper& operator=(const BlackBoxDumper&) = delete;

  // Writes the ring out if it is frozen; returns the file's path, or "" when it was
  // not frozen. Throws std::runtime_error when the file cannot be written.
  std::string poll();
  const std::vector<std::string>& files() const noexcept { return files_; }

 private:
  BlackBox& box_;
  std::string dir_;
  std::function<void(const std::string&)> report_;
  std::vector<TickRecord> snapshot_;
  std::vector<std::string> files_;
  bool listening_ = false;
};

}  // namespace microsim

#pragma once
// The progress of a long command (run, timing, encode, encode4d) as a person reads it:
// on a terminal, one line redrawn in place with elapsed against total, a bar, an ETA
// and the live figures that matter; in a log (no TTY), a plain line every few seconds
// instead; with --quiet, nothing. Main thread only; allocates, never blocks beyond the
// write to the stream.
#include <chrono>
#include <cstdio>
#include <string>

namespace microsim::cli {

class Progress {
 public:
  enum class Mode { kAuto, kTerminal, kLog, kQuiet };  // kAuto: kTerminal when `out` is a TTY

  // `task` starts each line ("run"); `total` is in `unit`s (0: not known, so no ETA);
  // `unit` is "s" for seconds of simulated time, or a count's name ("frames").
  Progress(std::string task, double total, std::string unit, Mode mode = Mode::kAuto, std::FILE* out = stderr);
  ~Progress();  // ends a terminal line left open
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // `done` of `total` so far, with the figures to show ("edits 120, tumour removed 4 %").
  // Cheap to call often: draws at most every 100 ms on a terminal, every 5 s in a
  // log. A job that ends within half a second (terminal) or 5 s (log) draws nothing.
  void update(double done, const std::string& figures = {});
  // A line of its own between progress lines ("black box: ... written to ..."): on a
  // terminal it replaces the progress line, which the next update() redraws below it.
  // Printed whatever the mode but kQuiet.
  void note(const std::string& text);
  // The last line, when any was drawn: done, with the final figures; ends the
  // terminal line.
  void finish(double done, const std::string& figures = {});

  Mode mode() const noexcept { return mode_; }
  // The line update() (or, with `last`, finish()) would draw now, without escapes.
  std::string line(double done, const std::string& figures, bool last = false) const;
  // How long the first line waits and how often lines follow [s] (defaults: 0.5 and
  // 0.1 on a terminal, 5 and 5 in a log).
  void setDelays(double first_s, double every_s) noexcept {
    first_s_ = first_s;
    every_s_ = every_s;
  }
  void setTotal(double total) noexcept { total_ = total; }

 private:
  void draw(double done, const std::string& figures, bool last);
  double elapsed() const;
  std::string task_, unit_;
  double total_;
  Mode mode_;
  std::FILE* out_;
  std::chrono::steady_clock::time_point t0_, last_draw_;
  bool drawn_ = false, open_line_ = false;
  double first_s_, every_s_;
};

// The mode for a command's --quiet and --json: --json keeps a log clean for the
// program reading it, so its progress goes to a terminal only.
Progress::Mode progressMode(bool quiet, bool json, std::FILE* out = stderr);

}  // namespace microsim::cli

#include "rt/cli/progress.h"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>

namespace microsim::cli {
namespace {

std::string fmt(const char* f, double a) {
  char b[64];
  std::snprintf(b, sizeof b, f, a);
  return b;
}

// "42 s", "3 min 05 s", "1 h 02 min".
std::string duration(double s) {
  if (!(s >= 0.0) || !std::isfinite(s)) return "?";
  const long t = long(std::lround(s));
  char b[32];
  if (t < 60) std::snprintf(b, sizeof b, "%ld s", t);
  else if (t < 3600) std::snprintf(b, sizeof b, "%ld min %02ld s", t / 60, t % 60);
  else std::snprintf(b, sizeof b, "%ld h %02ld min", t / 3600, (t / 60) % 60);
  return b;
}

std::string amount(double v, const std::string& unit) {
  return (v >= 100.0 || unit != "s" ? fmt("%.0f", v) : fmt("%.1f", v)) + (unit == "s" ? " s" : "");
}

}  // namespace

Progress::Progress(std::string task, double total, std::string unit, Mode mode, std::FILE* out)
    : task_(std::move(task)), unit_(std::move(unit)), total_(total), mode_(mode), out_(out),
      t0_(std::chrono::steady_clock::now()), last_draw_(t0_) {
  if (mode_ == Mode::kAuto) mode_ = isatty(fileno(out_)) ? Mode::kTerminal : Mode::kLog;
  first_s_ = mode_ == Mode::kTerminal ? 0.5 : 5.0;
  every_s_ = mode_ == Mode::kTerminal ? 0.1 : 5.0;
}

Progress::~Progress() {
  if (open_line_) std::fputc('\n', out_);
}

double Progress::elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
}

std::string Progress::line(double done, const std::string& figures, bool last) const {
  const double el = elapsed();
  std::string s = task_ + ": ";
  if (total_ > 0.0) {
    const double f = std::clamp(done / total_, 0.0, 1.0);
    if (mode_ == Mode::kTerminal) {
      const int filled = int(f * 20.0 + 0.5);
      s += "[" + std::string(size_t(filled), '#') + std::string(size_t(20 - filled), '.') + "] ";
    }
    if (unit_ == "%") s += fmt("%.0f %%", done);
    else s += amount(done, unit_) + " / " + amount(total_, unit_) + (unit_ == "s" ? "" : " " + unit_) + fmt(" (%.0f%%)", 100.0 * f);
    // A time-based task ends when its clock does; a count-based one at its rate so far.
    const double eta = unit_ == "s" ? total_ - done : (done > 0.0 ? el * (total_ - done) / done : -1.0);
    if (last) s += ", took " + duration(el);
    else s += ", elapsed " + duration(el) + ", ETA " + (done > 0.0 || unit_ == "s" ? duration(std::max(eta, 0.0)) : "?");
  } else {
    s += amount(done, unit_) + (unit_ == "s" ? "" : " " + unit_) + (last ? ", took " : ", elapsed ") + duration(el);
  }
  if (!figures.empty()) s += "; " + figures;
  return s;
}

void Progress::draw(double done, const std::string& figures, bool last) {
  if (mode_ == Mode::kQuiet) return;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_draw_).count();
  // A job done sooner than first_s_ needs no progress at all: finish() draws only
  // after an update has.
  if (!drawn_ && (last || elapsed() < first_s_)) return;
  if (!last && drawn_ && since < every_s_) return;
  last_draw_ = now;
  drawn_ = true;
  std::string text = line(done, figures, last);
  if (mode_ == Mode::kTerminal) {
    // A line wider than the terminal would wrap, and the carriage return would then
    // redraw only its last row: cut it to fit.
    winsize ws{};
    if (ioctl(fileno(out_), TIOCGWINSZ, &ws) == 0 && ws.ws_col > 8 && text.size() >= ws.ws_col) text.resize(ws.ws_col - 1);
    // Carriage return, the line, then erase whatever a longer previous line left.
    std::fprintf(out_, "\r%s\033[K", text.c_str());
    open_line_ = !last;
    if (last) std::fputc('\n', out_);
  } else {
    std::fprintf(out_, "%s\n", text.c_str());
  }
  std::fflush(out_);
}

Progress::Mode progressMode(bool quiet, bool json, std::FILE* out) {
  if (quiet || (json && !isatty(fileno(out)))) return Progress::Mode::kQuiet;
  return Progress::Mode::kAuto;
}

void Progress::update(double done, const std::string& figures) { draw(done, figures, false); }

void Progress::note(const std::string& text) {
  if (mode_ == Mode::kQuiet) return;
  if (open_line_) std::fputs("\r\033[K", out_);
  std::fprintf(out_, "%s\n", text.c_str());
  std::fflush(out_);
  open_line_ = false;
  last_draw_ = {};  // redraw the progress line at the next update
}

void Progress::finish(double done, const std::string& figures) {
  if (total_ > 0.0 && unit_ == "s") total_ = std::max(total_, done);
  draw(done, figures, true);
}

}  // namespace microsim::cli

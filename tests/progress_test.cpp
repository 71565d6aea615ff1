// The progress line of long commands (rt/progress.h): what it says, in place on a
// terminal, plain lines in a log, nothing when quiet.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "rt/cli/progress.h"

namespace microsim::cli {
namespace {

// Everything a Progress wrote to its stream.
class Captured {
 public:
  Captured() : f_(std::tmpfile()) {}
  ~Captured() { std::fclose(f_); }
  std::FILE* file() const { return f_; }
  std::string text() const {
    std::fflush(f_);
    std::rewind(f_);
    std::string s;
    for (int c; (c = std::fgetc(f_)) != EOF;) s += char(c);
    return s;
  }

 private:
  std::FILE* f_;
};

size_t count(const std::string& s, const std::string& what) {
  size_t n = 0;
  for (size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}

TEST(Progress, ALineGivesElapsedAgainstTotalAnEtaAndTheFigures) {
  Captured out;
  Progress p("run", 76.0, "s", Progress::Mode::kLog, out.file());
  const std::string l = p.line(19.0, "edits 120, tumour removed 4.0 %, period error p99 25 us");
  EXPECT_EQ(l.rfind("run: 19.0 s / 76.0 s (25%), elapsed 0 s, ETA 57 s; edits 120", 0), 0u) << l;
  EXPECT_NE(l.find("period error p99 25 us"), std::string::npos) << l;
  EXPECT_NE(p.line(76.0, "", true).find("took 0 s"), std::string::npos);
  Progress frames("encode4d", 12.0, "frames", Progress::Mode::kLog, out.file());
  EXPECT_EQ(frames.line(0.0, "").rfind("encode4d: 0 / 12 frames (0%), elapsed 0 s, ETA ?", 0), 0u) << frames.line(0, "");
  Progress unknown("run", 0.0, "s", Progress::Mode::kLog, out.file());
  EXPECT_EQ(unknown.line(5.0, ""), "run: 5.0 s, elapsed 0 s");
}

TEST(Progress, ALogGetsPlainLines) {
  Captured out;
  {
    Progress p("timing", 10.0, "s", Progress::Mode::kLog, out.file());
    p.setDelays(0.0, 0.0);
    for (int i = 1; i <= 3; ++i) p.update(double(i), "edits " + std::to_string(i));
    p.finish(10.0, "done");
  }
  const std::string s = out.text();
  EXPECT_EQ(count(s, "\n"), 4u) << s;
  EXPECT_EQ(count(s, "\r"), 0u) << s;
  EXPECT_EQ(count(s, "\033"), 0u) << s;
  EXPECT_NE(s.find("timing: 2.0 s / 10.0 s (20%)"), std::string::npos) << s;
  EXPECT_NE(s.find("timing: 10.0 s / 10.0 s (100%), took"), std::string::npos) << s;
}

TEST(Progress, ATerminalGetsOneLineRedrawnInPlace) {
  Captured out;
  {
    Progress p("run", 10.0, "s", Progress::Mode::kTerminal, out.file());
    p.setDelays(0.0, 0.0);
    for (int i = 1; i <= 5; ++i) p.update(double(i));
    p.finish(10.0);
  }
  const std::string s = out.text();
  EXPECT_EQ(count(s, "\r"), 6u) << s;      // each draw returns to the line's start,
  EXPECT_EQ(count(s, "\033[K"), 6u) << s;  // clears what a longer line left,
  EXPECT_EQ(count(s, "\n"), 1u) << s;      // and only the last ends the line
  EXPECT_NE(s.find("[##########..........] 5.0 s / 10.0 s"), std::string::npos) << s;
}

TEST(Progress, ShortJobsAndQuietOnesPrintNothing) {
  Captured out;
  {
    Progress p("encode", 100.0, "%", Progress::Mode::kLog, out.file());  // waits 5 s for its first line
    p.update(50.0);
    p.finish(100.0);
    Progress q("run", 10.0, "s", Progress::Mode::kQuiet, out.file());
    q.setDelays(0.0, 0.0);
    q.update(5.0);
    q.finish(10.0);
  }
  EXPECT_EQ(out.text(), "");
  EXPECT_EQ(progressMode(true, false), Progress::Mode::kQuiet);
  EXPECT_EQ(progressMode(false, false), Progress::Mode::kAuto);
}

}  // namespace
}  // namespace microsim::cli

#include "tests/test_support.h"

#include <thread>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <random>

namespace microsim::test {

bool haveFile(const std::string& path) {
  std::error_code ec;
  return std::filesystem::exists(path, ec);
}

TempDir::TempDir() {
  std::random_device rd;
  path_ = std::filesystem::temp_directory_path() / ("microsim-test-" + std::to_string(rd()) + std::to_string(rd()));
  std::filesystem::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

bool eventually(const std::function<bool()>& condition, std::chrono::milliseconds limit) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (!condition()) {
    if (std::chrono::steady_clock::now() >= end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

RunResult runMicrosim(const std::string& args) { return runCommand(std::string(MICROSIM_BINARY) + " " + args); }

RunResult runCommand(const std::string& command) {
  RunResult r;
  const std::string cmd = command + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

InstrumentSpec instrument(const std::string& name, double tip_radius_mm) {
  static const InstrumentTable table;
  const InstrumentType* t = table.find(name);
  if (!t) throw std::runtime_error("no instrument " + name);
  InstrumentSpec s = t->spec;
  s.tip_radius_mm = tip_radius_mm;
  return s;
}

}  // namespace microsim::test

#include "tests/test_support.h"

#include <cstdlib>

#include "scene/llo_encode.h"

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

bool noSkips() {
  const char* v = std::getenv("MICROSIM_NO_SKIPS");
  return v && std::string(v) == "1";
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

Llo labelPhantom(const std::function<uint8_t(glm::dvec3)>& label_at, uint8_t sample, int n) {
  Volume v;
  v.dims = glm::ivec3(n);
  v.samples.assign(v.voxelCount(), 0);
  v.labels.assign(v.voxelCount(), 0);
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x)
        if (const uint8_t l = label_at(glm::dvec3(x, y, z) + 0.5)) {
          v.samples[v.index(x, y, z)] = sample;
          v.labels[v.index(x, y, z)] = l;
        }
  return encodeLlo(v, {8, 0.0, 0}, nullptr, 4096, 4096);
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

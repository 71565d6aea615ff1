#include "rt/sim/config_dir.h"


#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "scene/error.h"

namespace microsim {
namespace fs = std::filesystem;

namespace {
std::string& chosen() {
  static std::string dir;  // set once by main(), before any thread starts
  return dir;
}

bool isFolder(const std::string& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

// Absolute, with links followed where they exist (a build tree's share/ link), so that a
// path found inside the folder compares equal to one named through it.
std::string followed(const fs::path& p) {
  std::error_code ec;
  const fs::path c = fs::weakly_canonical(fs::absolute(p), ec);
  return (ec ? fs::absolute(p) : c).lexically_normal().string();
}

std::string besideBinary() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return "share/microsim/config";
  return followed(exe.parent_path().parent_path() / "share" / "microsim" / "config");
}
}  // namespace

void setConfigDir(const std::string& dir) {
  if (!isFolder(dir)) throw InputError("--config-dir", "'" + dir + "' is not a folder");
  chosen() = followed(dir);
}

std::string configDirSource() {
  if (!chosen().empty()) return "--config-dir";
  const char* env = std::getenv("MICROSIM_CONFIG");
  if (env && *env) return "MICROSIM_CONFIG";
  return "beside the binary";
}

std::string configDir() {
  if (!chosen().empty()) return chosen();
  const char* env = std::getenv("MICROSIM_CONFIG");
  if (env && *env) {
    if (!isFolder(env)) throw InputError("MICROSIM_CONFIG", std::string("'") + env + "' is not a folder");
    return followed(env);
  }
  return besideBinary();
}

std::string configPath(const std::string& relative) {
  std::string dir;
  try {
    dir = configDir();
  } catch (const InputError&) {
    dir = besideBinary();  // callers that only look; the command itself reports the variable
  }
  return relative.empty() ? dir : (fs::path(dir) / relative).string();
}

std::string shippedConfig(const std::string& relative) {
  const std::string dir = configDir();
  if (!isFolder(dir))
    throw InputError("the config folder", dir + " (" + configDirSource() + ") does not exist: give --config-dir DIR or MICROSIM_CONFIG, "
                                               "or install microsim (cmake --install) so that it lies beside the binary");
  return (fs::path(dir) / relative).string();
}

}  // namespace microsim

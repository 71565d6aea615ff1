#include "scene/input_limits.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>

#include "scene/error.h"

namespace microsim {
namespace fs = std::filesystem;

namespace {

constexpr uint64_t kMiB = uint64_t(1) << 20;
constexpr uint64_t kGiB = uint64_t(1) << 30;

std::atomic<uint64_t> g_budget{0};  // 0: not set, the default
std::atomic<bool> g_outside{false};

std::string mib(uint64_t bytes) {
  if (bytes == UINT64_MAX) return "more than 16 EiB";
  if (bytes < 16 * kMiB) return std::to_string(bytes) + " bytes";
  return std::to_string((bytes + kMiB - 1) / kMiB) + " MiB";
}

// Opens path for reading without blocking on a FIFO, and insists on a regular file.
int openRegular(const std::string& path, const std::string& what, uint64_t& size) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
  if (fd < 0) throw InputError(path, "cannot open the " + what + ": " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    ::close(fd);
    throw InputError(path, "cannot read the " + what + ": " + std::strerror(errno));
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    throw InputError(path, "the " + what + " is not a regular file (" +
                               std::string(S_ISDIR(st.st_mode) ? "a folder" : S_ISFIFO(st.st_mode) ? "a FIFO"
                                                                : S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode) ? "a device"
                                                                                                               : "not a file") +
                               "): only regular files are read");
  }
  size = uint64_t(st.st_size);
  return fd;
}

std::string readFd(int fd, const std::string& path, const std::string& what, uint64_t n) {
  std::string out(size_t(n), '\0');
  uint64_t at = 0;
  while (at < n) {
    const ssize_t got = ::read(fd, out.data() + at, size_t(std::min<uint64_t>(n - at, kGiB)));
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) {
      ::close(fd);
      throw InputError(path, "the " + what + " ended after " + std::to_string(at) + " of its " + std::to_string(n) +
                                 " bytes" + (got < 0 ? std::string(": ") + std::strerror(errno) : std::string()));
    }
    at += uint64_t(got);
  }
  ::close(fd);
  return out;
}

fs::path normal(const std::string& p) {
  std::error_code ec;
  fs::path a = fs::absolute(p, ec);
  if (ec) a = fs::path(p);
  return a.lexically_normal();
}

}  // namespace

uint64_t defaultMemoryBudget() noexcept {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  const uint64_t phys = pages > 0 && page > 0 ? uint64_t(pages) * uint64_t(page) : 8 * kGiB;
  return std::clamp<uint64_t>(phys / 2, kGiB, 16 * kGiB);
}

uint64_t memoryBudget() noexcept {
  const uint64_t b = g_budget.load(std::memory_order_relaxed);
  return b ? b : defaultMemoryBudget();
}

void setMemoryBudget(uint64_t bytes) noexcept { g_budget.store(bytes, std::memory_order_relaxed); }

uint64_t parseMemorySize(const std::string& text, const std::string& what) {
  size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  uint64_t unit = kMiB;
  const std::string rest = used ? text.substr(used) : text;
  if (rest == "G" || rest == "GiB" || rest == "g") unit = kGiB;
  else if (rest == "M" || rest == "MiB" || rest == "m" || rest.empty()) unit = kMiB;
  else if (rest == "K" || rest == "KiB" || rest == "k") unit = 1024;
  else used = 0;
  if (used == 0 || !(v > 0.0) || v * double(unit) > 1e18)
    throw InputError(what, "'" + text + "' is not a size (a number of MiB, or with K, M or G)");
  const uint64_t bytes = uint64_t(v * double(unit));
  if (bytes < 64 * kMiB) throw InputError(what, "'" + text + "' is under the least budget of 64 MiB");
  return bytes;
}

uint64_t addSat(uint64_t a, uint64_t b) noexcept { return a > UINT64_MAX - b ? UINT64_MAX : a + b; }
uint64_t mulSat(uint64_t a, uint64_t b) noexcept { return a != 0 && b > UINT64_MAX / a ? UINT64_MAX : a * b; }

void checkMemory(const std::string& source, const std::string& what, uint64_t bytes) {
  const uint64_t budget = memoryBudget();
  if (bytes > budget)
    throw InputError(source, what + " needs " + mib(bytes) + ", more than the memory budget of " + mib(budget) +
                                 " (--max-memory)");
}

uint64_t regularFileSize(const std::string& path, const std::string& what) {
  uint64_t size = 0;
  ::close(openRegular(path, what, size));
  return size;
}

std::string readRegularFile(const std::string& path, const std::string& what, uint64_t max_bytes) {
  uint64_t size = 0;
  const int fd = openRegular(path, what, size);
  if (size > max_bytes) {
    ::close(fd);
    throw InputError(path, "the " + what + " is " + std::to_string(size) + " bytes, more than the " +
                               std::to_string(max_bytes) + " it may be");
  }
  try {
    checkMemory(path, "the " + what, size);
  } catch (...) {
    ::close(fd);
    throw;
  }
  return readFd(fd, path, what, size);
}

std::string readRegularFilePrefix(const std::string& path, const std::string& what, uint64_t n) {
  uint64_t size = 0;
  const int fd = openRegular(path, what, size);
  if (size < n) {
    ::close(fd);
    throw InputError(path, "the " + what + " holds " + std::to_string(size) + " bytes, but " + std::to_string(n) +
                               " are needed");
  }
  try {
    checkMemory(path, "the " + what, n);
  } catch (...) {
    ::close(fd);
    throw;
  }
  return readFd(fd, path, what, n);
}

void setOutsidePathsAllowed(bool allowed) noexcept { g_outside.store(allowed, std::memory_order_relaxed); }
bool outsidePathsAllowed() noexcept { return g_outside.load(std::memory_order_relaxed); }

bool pathInside(const std::string& path, const std::string& folder) {
  const fs::path rel = normal(path).lexically_relative(normal(folder));
  return !rel.empty() && *rel.begin() != "..";
}

std::string resolveInsidePath(const std::string& name, const std::string& base_dir, const std::string& source,
                              const std::string& field, const std::vector<std::string>& also) {
  if (name.empty()) throw InputError(source, "field '" + field + "': expected a file name");
  const fs::path p(name);
  const std::string base = base_dir.empty() ? "." : base_dir;
  const std::string resolved = p.is_absolute() ? name : (fs::path(base) / p).lexically_normal().string();
  if (outsidePathsAllowed() || pathInside(resolved, base)) return resolved;
  for (const std::string& f : also)
    if (pathInside(resolved, f)) return resolved;
  std::string allowed = normal(base).string();
  for (const std::string& f : also) allowed += ", " + normal(f).string();
  throw InputError(source, "field '" + field + "': '" + name + "' lies outside the folders a path in this file may name (" +
                               allowed + "); pass --allow-outside-paths to allow it");
}

}  // namespace microsim

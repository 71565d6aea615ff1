#include "scene/isolated_read.h"

#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>

#include "scene/input_limits.h"

namespace microsim {
namespace {

void writeAll(int fd, const std::string& b) {
  size_t at = 0;
  while (at < b.size()) {
    const ssize_t n = ::write(fd, b.data() + at, b.size() - at);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;
    at += size_t(n);
  }
}

// What the child sends: a tag (1 read, 0 refused), then the bytes, or the InputError's
// source and message.
std::string refusal(const std::string& source, const std::string& what) {
  WireOut o;
  o.pod(uint8_t(0));
  o.text(source);
  o.text(what);
  return std::move(o.b);
}

// Caps this process's address space at what it maps now plus `more` bytes.
void limitAddressSpace(uint64_t more) {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (!f) return;
  unsigned long long pages = 0;
  const bool ok = std::fscanf(f, "%llu", &pages) == 1;
  std::fclose(f);
  if (!ok) return;
  const uint64_t now = uint64_t(pages) * uint64_t(::sysconf(_SC_PAGESIZE));
  const rlimit cap{rlim_t(now + more), rlim_t(now + more)};
  ::setrlimit(RLIMIT_AS, &cap);
}

}  // namespace

std::string readIsolated(const std::string& path, const std::string& library, const std::string& kind, int limit_s,
                         const std::function<std::string()>& read) {
  int fds[2];
  if (::pipe(fds) != 0) throw InputError(path, std::string("cannot start the reader process: ") + std::strerror(errno));
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    throw InputError(path, std::string("cannot start the reader process: ") + std::strerror(errno));
  }
  if (pid == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);  // never outlive the reader that waits for it
    const rlimit no_core{0, 0};
    ::setrlimit(RLIMIT_CORE, &no_core);  // a library's abort leaves no core file behind
    // Nor runs the parent's crash handlers (a black-box dump, a fuzzer's report): the
    // parent reports it.
    for (int sig : {SIGABRT, SIGSEGV, SIGBUS, SIGFPE, SIGILL}) ::signal(sig, SIG_DFL);
    // The library may allocate what a hostile header says before it reads a byte: the
    // child's address space may grow by the memory budget (and 256 MiB for the library's
    // own), no more, so that such an allocation fails at once instead of filling memory.
    limitAddressSpace(memoryBudget() + (uint64_t(256) << 20));
    if (::getppid() == 1) ::_exit(1);
    ::close(fds[0]);
    std::string out;
    try {
      WireOut o;
      o.pod(uint8_t(1));
      o.b += read();
      out = std::move(o.b);
    } catch (const InputError& e) {
      out = refusal(e.source(), e.what());
    } catch (const std::exception& e) {
      out = refusal(path, path + ": " + e.what());
    }
    writeAll(fds[1], out);
    ::_exit(0);  // no atexit handlers: the parent's library state is the parent's
  }
  ::close(fds[1]);
  std::string got;
  char buf[1 << 16];
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(limit_s);
  bool timed_out = false;
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      timed_out = true;
      break;
    }
    pollfd p{fds[0], POLLIN, 0};
    const int rc = ::poll(&p, 1, int(left.count()));
    if (rc < 0 && errno == EINTR) continue;
    if (rc <= 0) continue;
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    got.append(buf, size_t(n));
  }
  ::close(fds[0]);
  if (timed_out) ::kill(pid, SIGKILL);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (timed_out)
    throw InputError(path, library + " did not finish reading the file in " + std::to_string(limit_s) + " s: " + kind);
  if (WIFSIGNALED(status))
    throw InputError(path, library + " crashed reading the file (signal " + std::to_string(WTERMSIG(status)) + "): " + kind);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || got.empty())
    throw InputError(path, library + " failed reading the file (its reader process exited with " +
                               std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + "): " + kind);
  WireIn in{got, path};
  if (in.pod<uint8_t>() != 1) {
    // The child's InputError, as it was: its source, and its message without the
    // "source: " that InputError puts in front.
    const std::string source = in.text(), what = in.text();
    const std::string prefix = source + ": ";
    throw InputError(source, what.rfind(prefix, 0) == 0 ? what.substr(prefix.size()) : what);
  }
  return got.substr(1);
}

}  // namespace microsim

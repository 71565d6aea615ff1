// readSession(): the HDF5 read in a child process, its result back through a pipe.
#include <poll.h>
#include <sys/prctl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <type_traits>

#include "rt/record/session_file.h"
#include "scene/error.h"

namespace microsim {
namespace {

// The wire format between child and parent: plain values, strings and arrays as a
// u64 length and their bytes. Both ends are this build, so no versioning.
struct Out {
  std::string b;
  template <typename T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    b.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void text(const std::string& s) {
    pod(uint64_t(s.size()));
    b += s;
  }
  template <typename T>
  void rows(const std::vector<T>& v) {
    pod(uint64_t(v.size()));
    if (!v.empty()) b.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
};

struct In {
  const std::string& b;
  const std::string& path;
  size_t at = 0;
  void need(size_t n) {
    if (b.size() - at < n) throw InputError(path, "the reader process returned a short result");
  }
  template <typename T>
  T pod() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, b.data() + at, sizeof v);
    at += sizeof v;
    return v;
  }
  std::string text() {
    const uint64_t n = pod<uint64_t>();
    need(n);
    std::string s = b.substr(at, n);
    at += n;
    return s;
  }
  template <typename T>
  std::vector<T> rows() {
    const uint64_t n = pod<uint64_t>();
    if (n > (b.size() - at) / sizeof(T)) throw InputError(path, "the reader process returned a short result");
    std::vector<T> v(n);
    if (n) std::memcpy(v.data(), b.data() + at, n * sizeof(T));
    at += n * sizeof(T);
    return v;
  }
};

// Every field, in one order for both directions.
template <typename Text, typename Num>
void eachMetaField(SessionMeta& m, Text text, Num num) {
  for (std::string* s : {&m.software_version, &m.trainee, &m.started_utc, &m.scenario_path, &m.scenario_json, &m.config_dir,
                         &m.tissues_path, &m.tissues_json, &m.instruments_path, &m.instruments_json, &m.tf_path, &m.tf_json, &m.device, &m.device_name,
                         &m.device_config_path, &m.device_config_json, &m.volume, &m.initial_llo_checksum, &m.branched_from})
    text(*s);
  num(m.max_force_n);
  num(m.max_stiffness_n_per_mm);
  for (auto& d : m.dims) num(d);
  for (auto& s : m.spacing_mm) num(s);
  num(m.period_ns);
  num(m.start_monotonic_ns);
  num(m.branched_at_s);
}
template <typename Text, typename Num>
void eachSummaryField(SessionSummary& s, Text text, Num num) {
  num(s.ticks);
  num(s.recorded_ticks);
  num(s.dropped_ticks);
  text(s.final_llo_checksum);
  num(s.seconds);
  num(s.score);
  num(s.tumour_removed_fraction);
  num(s.healthy_removed_mm3);
  num(s.approach_removed_mm3);
  num(s.edits_sent);
  text(s.ended_utc);
}

std::string encode(SessionRecording& r) {
  Out o;
  o.pod(uint8_t(1));  // read
  auto text = [&](std::string& s) { o.text(s); };
  auto num = [&](auto& v) { o.pod(v); };
  eachMetaField(r.meta, text, num);
  o.pod(uint8_t(r.summary ? 1 : 0));
  if (r.summary) eachSummaryField(*r.summary, text, num);
  o.rows(r.ticks);
  o.rows(r.events);
  return std::move(o.b);
}

SessionRecording decode(const std::string& b, const std::string& path) {
  In in{b, path};
  if (in.pod<uint8_t>() != 1) {
    // The child's InputError, as it was: its source, and its message without the
    // "source: " that InputError puts in front.
    const std::string source = in.text(), what = in.text();
    const std::string prefix = source + ": ";
    throw InputError(source, what.rfind(prefix, 0) == 0 ? what.substr(prefix.size()) : what);
  }
  SessionRecording r;
  auto text = [&](std::string& s) { s = in.text(); };
  auto num = [&](auto& v) { v = in.pod<std::remove_reference_t<decltype(v)>>(); };
  eachMetaField(r.meta, text, num);
  if (in.pod<uint8_t>()) {
    r.summary.emplace();
    eachSummaryField(*r.summary, text, num);
  }
  r.ticks = in.rows<SessionTick>();
  r.events = in.rows<SessionEvent>();
  return r;
}

void writeAll(int fd, const std::string& b) {
  size_t at = 0;
  while (at < b.size()) {
    const ssize_t n = ::write(fd, b.data() + at, b.size() - at);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;
    at += size_t(n);
  }
}

}  // namespace

SessionRecording readSession(const std::string& path, int limit_s) {
  int fds[2];
  if (pipe(fds) != 0) throw InputError(path, std::string("cannot start the reader process: ") + std::strerror(errno));
  const pid_t pid = fork();
  if (pid < 0) {
    close(fds[0]);
    close(fds[1]);
    throw InputError(path, std::string("cannot start the reader process: ") + std::strerror(errno));
  }
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);  // never outlive the reader that waits for it
    if (getppid() == 1) _exit(1);
    close(fds[0]);
    std::string out;
    try {
      SessionRecording r = readSessionInThisProcess(path);
      out = encode(r);
    } catch (const InputError& e) {
      Out o;
      o.pod(uint8_t(0));
      o.text(e.source());
      o.text(e.what());
      out = std::move(o.b);
    } catch (const std::exception& e) {
      Out o;
      o.pod(uint8_t(0));
      o.text(path);
      o.text(path + ": " + e.what());
      out = std::move(o.b);
    }
    writeAll(fds[1], out);
    _exit(0);  // no atexit handlers: the parent's HDF5 state is the parent's
  }
  close(fds[1]);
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
    const int rc = poll(&p, 1, int(left.count()));
    if (rc < 0 && errno == EINTR) continue;
    if (rc <= 0) continue;
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    got.append(buf, size_t(n));
  }
  close(fds[0]);
  if (timed_out) kill(pid, SIGKILL);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (timed_out)
    throw InputError(path, "HDF5 did not finish reading the file in " + std::to_string(limit_s) + " s: a corrupt recording");
  if (WIFSIGNALED(status))
    throw InputError(path, "libhdf5 crashed reading the file (signal " + std::to_string(WTERMSIG(status)) + "): a corrupt recording");
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || got.empty())
    throw InputError(path, "libhdf5 failed reading the file (its reader process exited with " +
                               std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + "): a corrupt recording");
  return decode(got, path);
}

}  // namespace microsim

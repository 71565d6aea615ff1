#pragma once
// Reading a file through a library that a hostile file can crash, abort or hang (libhdf5,
// GDCM: Debian builds GDCM with its assertions on, and a damaged DICOM header trips one):
// the read runs in a forked child process with a time limit, and only its result comes
// back, as bytes through a pipe. Setup time, main thread; blocks until the child ends or
// the limit passes; allocates.
#include <cstdint>
#include <cstring>
#include <functional>
#include <string>
#include <type_traits>
#include <vector>

#include "scene/error.h"

namespace microsim {

// Runs `read` in a child process (which inherits the memory budget and every other
// setting) and returns the bytes it returned. The child's InputError is thrown here as it
// was. A crash, an abnormal exit or `limit_s` passing becomes an InputError naming `path`
// and `library`, calling the file `kind` ("a corrupt recording").
std::string readIsolated(const std::string& path, const std::string& library, const std::string& kind, int limit_s,
                         const std::function<std::string()>& read);

// The wire format between the child and the parent: plain values, strings and arrays as
// a u64 length and their bytes. Both ends are this build, so nothing is versioned.
struct WireOut {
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

// Reads what WireOut wrote; a short result is an InputError naming `path`.
struct WireIn {
  const std::string& b;
  const std::string& path;
  size_t at = 0;
  void need(size_t n) const {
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

}  // namespace microsim

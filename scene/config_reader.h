#pragma once
// The one strict reader behind every JSON file microsim reads: scenarios, transfer
// functions, tissue tables, probe scripts, device configs and raw-volume sidecars.
// Each parser declares the keys an object may hold next to the struct it fills; a
// key outside that list is refused with the file, the key's path (for example
// `tool.radius_mn`) and the nearest known key, because a typo that silently falls
// back to a default gives the instructor a scenario other than the one written down.
// Every value keeps its range check, and a wrong type names the expected one.
//
// Setup time only, on any thread: allocates, and throws InputError (exit 2 in the
// CLI). The schemas under config/schema/ describe the same keys for editors; a test
// holds the two to each other.
#include <nlohmann/json.hpp>

#include <glm/glm.hpp>
#include <initializer_list>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace microsim::cfg {

using Json = nlohmann::json;
// The keys one kind of object may hold. Parsers keep them as constant arrays beside
// the struct they fill, for example `constexpr std::string_view kToolKeys[]{"kind", "radius_mm"};`.
using Keys = std::span<const std::string_view>;
// The values a string field may take, written in place: `{"usb", "falcon"}`.
using Options = std::initializer_list<std::string_view>;

// The key editors use to find a file's schema; accepted at the top level of every file.
inline constexpr std::string_view kSchemaKey = "$schema";

// Parses a whole file's text; it must be one JSON object. The error names the line
// and column where parsing stopped.
Json parseObjectText(std::string_view text, const std::string& source);
// Reads a regular file of at most 16 MiB whole; `what` names its kind in the error
// ("cannot open the scenario: ..."). Never blocks on a FIFO or reads a device.
std::string readTextFile(const std::string& path, const std::string& what);

// The known key nearest to `key` by edit distance (transpositions count once), or ""
// when `known` is empty.
std::string nearestKey(std::string_view key, Keys known);

// One JSON object of a file, checked against its known keys on construction.
class Object {
 public:
  // Throws unless `j` is an object whose every key is in `known` (or is "$schema"
  // where `path` is empty, the top level). `path` is the object's place in the file
  // ("", "tool", "variants[1]"); `source` must outlive the Object.
  Object(const Json& j, const std::string& source, std::string path, Keys known);

  const Json& json() const noexcept { return *j_; }
  const std::string& source() const noexcept { return *source_; }
  bool has(std::string_view key) const;
  const Json& at(std::string_view key) const;  // the raw value; the key must be present
  // "tool.radius_mm", or "radius_mm" at the top level.
  std::string field(std::string_view key) const;
  [[noreturn]] void fail(std::string_view key, const std::string& what) const;

  // Absent keys give `dflt`; present ones must have the type and lie in lo..hi.
  double number(std::string_view key, double lo, double hi, double dflt) const;
  double requiredNumber(std::string_view key, double lo, double hi) const;
  int64_t integer(std::string_view key, int64_t lo, int64_t hi, int64_t dflt) const;
  bool flag(std::string_view key, bool dflt) const;
  std::string text(std::string_view key, const std::string& dflt) const;
  std::string requiredText(std::string_view key) const;
  // A string that must be one of `options`.
  std::string choice(std::string_view key, Keys options, const std::string& dflt) const;
  std::string choice(std::string_view key, Options options, const std::string& dflt) const {
    return choice(key, Keys(options.begin(), options.size()), dflt);
  }
  // Exactly N numbers in lo..hi ("expected [x, y, z]" names the shape).
  std::vector<double> numbers(std::string_view key, size_t n, double lo, double hi, const std::string& shape) const;
  glm::dvec3 vec3(std::string_view key, double lo, double hi) const;

  // A nested object (required to be an object when present).
  Object child(std::string_view key, Keys known) const;
  // An array; `min_size` elements at least, `shape` in the error.
  const Json& array(std::string_view key, size_t min_size, const std::string& shape) const;
  // Element i of the array at `key`, as an object with `known` keys.
  Object element(std::string_view key, size_t i, Keys known) const;
  // Each member of an object keyed by label number ("0".."255"), as an object.
  // Calls fn(label, Object) in key order.
  template <typename Fn>
  void eachLabel(std::string_view key, Keys known, Fn&& fn) const {
    const Json& m = at(key);
    if (!m.is_object()) fail(key, "expected an object keyed by label number");
    for (auto it = m.begin(); it != m.end(); ++it) {
      const int label = labelNumber(key, it.key());
      fn(label, Object(it.value(), *source_, field(key) + "." + it.key(), known));
    }
  }

 private:
  int labelNumber(std::string_view key, const std::string& member) const;
  std::string elementPath(std::string_view key, size_t i) const;
  const Json* j_;
  const std::string* source_;
  std::string path_;
};

// "0.1" rather than "0.100000": ranges in messages read as written in the file.
std::string formatNumber(double v);

}  // namespace microsim::cfg

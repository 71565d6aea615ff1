#include "scene/config_reader.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "scene/error.h"
#include "scene/input_limits.h"

namespace microsim::cfg {
namespace {

// Optimal string alignment distance: insertions, deletions, substitutions and
// adjacent transpositions ("opacty" is one from "opacity", "radisu_mm" one from
// "radius_mm").
size_t editDistance(std::string_view a, std::string_view b) {
  const size_t n = a.size(), m = b.size();
  std::vector<size_t> d((n + 1) * (m + 1));
  auto at = [&](size_t i, size_t j) -> size_t& { return d[i * (m + 1) + j]; };
  for (size_t i = 0; i <= n; ++i) at(i, 0) = i;
  for (size_t j = 0; j <= m; ++j) at(0, j) = j;
  for (size_t i = 1; i <= n; ++i)
    for (size_t j = 1; j <= m; ++j) {
      const size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      at(i, j) = std::min({at(i - 1, j) + 1, at(i, j - 1) + 1, at(i - 1, j - 1) + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) at(i, j) = std::min(at(i, j), at(i - 2, j - 2) + 1);
    }
  return at(n, m);
}

std::string typeName(const Json& v) {
  if (v.is_object()) return "an object";
  if (v.is_array()) return "an array";
  if (v.is_string()) return "a string";
  if (v.is_boolean()) return "true/false";
  if (v.is_number()) return "a number";
  return "null";
}

}  // namespace

std::string formatNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

Json parseObjectText(std::string_view text, const std::string& source) {
  Json j;
  try {
    j = Json::parse(text);
  } catch (const Json::exception& e) {
    // A syntax error, or a number too large for a double (out_of_range 406).
    // nlohmann's message carries "line L, column C"; keep that part.
    std::string what = e.what();
    const size_t at = what.find("line ");
    throw InputError(source, "not valid JSON" + (at == std::string::npos ? std::string() : " at " + what.substr(at)));
  }
  if (!j.is_object()) throw InputError(source, "expected a JSON object at the top level, found " + typeName(j));
  return j;
}

std::string readTextFile(const std::string& path, const std::string& what) {
  return readRegularFile(path, what, kMaxConfigBytes);
}

std::string nearestKey(std::string_view key, Keys known) {
  std::string best;
  size_t best_d = SIZE_MAX;
  for (std::string_view k : known) {
    const size_t d = editDistance(key, k);
    if (d < best_d) {
      best_d = d;
      best = std::string(k);
    }
  }
  return best;
}

Object::Object(const Json& j, const std::string& source, std::string path, Keys known)
    : j_(&j), source_(&source), path_(std::move(path)) {
  if (!j.is_object())
    throw InputError(source, (path_.empty() ? std::string("the file") : "field '" + path_ + "'") + ": expected an object, found " +
                                 typeName(j));
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& k = it.key();
    if (path_.empty() && k == kSchemaKey) continue;
    if (std::find(known.begin(), known.end(), std::string_view(k)) != known.end()) continue;
    std::string what = "unknown key";
    const std::string near = nearestKey(k, known);
    if (!near.empty()) what += "; did you mean '" + near + "'?";
    std::string list;
    for (std::string_view n : known) list += (list.empty() ? "" : ", ") + std::string(n);
    what += list.empty() ? " (this object takes no keys)" : " (known keys: " + list + ")";
    fail(k, what);
  }
}

bool Object::has(std::string_view key) const { return j_->contains(key); }

const Json& Object::at(std::string_view key) const {
  const auto it = j_->find(key);
  if (it == j_->end()) fail(key, "required");
  return *it;
}

std::string Object::field(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

void Object::fail(std::string_view key, const std::string& what) const {
  throw InputError(*source_, "field '" + field(key) + "': " + what);
}

double Object::number(std::string_view key, double lo, double hi, double dflt) const {
  return has(key) ? requiredNumber(key, lo, hi) : dflt;
}

double Object::requiredNumber(std::string_view key, double lo, double hi) const {
  const Json& v = at(key);
  const std::string range = formatNumber(lo) + ".." + formatNumber(hi);
  if (!v.is_number()) fail(key, "expected a number in " + range + ", found " + typeName(v));
  const double x = v.get<double>();
  if (!(x >= lo && x <= hi)) fail(key, formatNumber(x) + " is outside " + range);
  return x;
}

int64_t Object::integer(std::string_view key, int64_t lo, int64_t hi, int64_t dflt) const {
  if (!has(key)) return dflt;
  const Json& v = at(key);
  const std::string range = std::to_string(lo) + ".." + std::to_string(hi);
  const bool whole = v.is_number_integer() || (v.is_number_float() && std::floor(v.get<double>()) == v.get<double>());
  if (!whole) fail(key, "expected an integer in " + range + ", found " + (v.is_number() ? "a fraction" : typeName(v)));
  const double x = v.get<double>();
  if (!(x >= double(lo) && x <= double(hi))) fail(key, formatNumber(x) + " is outside " + range);
  return int64_t(x);
}

bool Object::flag(std::string_view key, bool dflt) const {
  if (!has(key)) return dflt;
  const Json& v = at(key);
  if (!v.is_boolean()) fail(key, "expected true or false, found " + typeName(v));
  return v.get<bool>();
}

std::string Object::text(std::string_view key, const std::string& dflt) const {
  return has(key) ? requiredText(key) : dflt;
}

std::string Object::requiredText(std::string_view key) const {
  const Json& v = at(key);
  if (!v.is_string()) fail(key, "expected a string, found " + typeName(v));
  return v.get<std::string>();
}

std::string Object::choice(std::string_view key, Keys options, const std::string& dflt) const {
  if (!has(key)) return dflt;
  const std::string s = requiredText(key);
  if (std::find(options.begin(), options.end(), std::string_view(s)) != options.end()) return s;
  std::string list;
  for (std::string_view o : options) list += (list.empty() ? "" : ", ") + std::string(o);
  fail(key, "'" + s + "' is not one of " + list);
}

std::vector<double> Object::numbers(std::string_view key, size_t n, double lo, double hi, const std::string& shape) const {
  const Json& v = at(key);
  if (!v.is_array() || v.size() != n) fail(key, "expected " + shape);
  std::vector<double> out(n);
  for (size_t i = 0; i < n; ++i) {
    const std::string range = formatNumber(lo) + ".." + formatNumber(hi);
    const std::string at_i = "field '" + elementPath(key, i) + "': ";
    if (!v[i].is_number()) throw InputError(*source_, at_i + "expected a number in " + range + ", found " + typeName(v[i]));
    out[i] = v[i].get<double>();
    if (!(out[i] >= lo && out[i] <= hi)) throw InputError(*source_, at_i + formatNumber(out[i]) + " is outside " + range);
  }
  return out;
}

glm::dvec3 Object::vec3(std::string_view key, double lo, double hi) const {
  const std::vector<double> v = numbers(key, 3, lo, hi, "[x, y, z]");
  return {v[0], v[1], v[2]};
}

Object Object::child(std::string_view key, Keys known) const { return Object(at(key), *source_, field(key), known); }

const Json& Object::array(std::string_view key, size_t min_size, const std::string& shape) const {
  const Json& v = at(key);
  if (!v.is_array() || v.size() < min_size) fail(key, "expected " + shape);
  return v;
}

std::string Object::elementPath(std::string_view key, size_t i) const { return field(key) + "[" + std::to_string(i) + "]"; }

Object Object::element(std::string_view key, size_t i, Keys known) const {
  return Object(at(key).at(i), *source_, elementPath(key, i), known);
}

int Object::labelNumber(std::string_view key, const std::string& member) const {
  const bool digits = !member.empty() && member.size() <= 3 && member.find_first_not_of("0123456789") == std::string::npos;
  if (!digits || std::stoi(member) > 255)
    throw InputError(*source_, "field '" + field(key) + "." + member + "': key must be a label number 0..255");
  return std::stoi(member);
}

}  // namespace microsim::cfg

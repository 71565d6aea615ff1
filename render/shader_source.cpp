#include "render/shader_source.h"

namespace microsim::shaders {
namespace {
constexpr const char* kDefineNames[Variant::kFlagCount] = {"MS_SHADING", "MS_PREINT", "MS_LABELS", "MS_LOD", "MS_PAGED"};
}

std::string assemble(const Stage& s, Lines lines) {
  std::string out = "#version 450 core\n";
  if (lines == Lines::kNamed) out += "#extension GL_GOOGLE_cpp_style_line_directive : require\n";
  if (s.variant) {
    const Variant& v = *s.variant;
    for (size_t f = 0; f < Variant::kFlagCount; ++f) {
      if (f == Variant::kPaged && v.border < 0) continue;  // only proxy shaders know paging
      out += std::string("#define ") + kDefineNames[f] + (v.flags.test(f) ? " 1\n" : " 0\n");
    }
    if (v.border >= 0) out += "#define MS_BORDER " + std::to_string(v.border) + "\n";
  }
  for (size_t i = 0; i < s.files.size(); ++i) {
    const Embedded& e = embedded(s.files[i]);
    out += lines == Lines::kNamed ? "#line 1 \"" + std::string(e.path) + "\"\n" : "#line 1 " + std::to_string(i) + "\n";
    out += e.text;
    if (!out.empty() && out.back() != '\n') out += '\n';
  }
  return out;
}

namespace {
// The digits at log[i...], their value in n; the index after them (i where none).
size_t digits(const std::string& log, size_t i, size_t& n) {
  n = 0;
  size_t j = i;
  while (j < log.size() && log[j] >= '0' && log[j] <= '9' && j - i < 9) n = n * 10 + size_t(log[j++] - '0');
  return j;
}
}  // namespace

std::string nameLines(const std::string& log, const Stage& s) {
  std::string out;
  out.reserve(log.size() + 64);
  size_t i = 0;
  while (i < log.size()) {
    const bool at_start = i == 0 || log[i - 1] == '\n' || log[i - 1] == ' ' || log[i - 1] == '\t';
    size_t n = 0, line = 0, col = 0;
    const size_t a = at_start ? digits(log, i, n) : i;
    if (a > i && n < s.files.size() && a < log.size()) {
      const std::string path = embedded(s.files[n]).path;
      if (log[a] == ':') {  // Mesa: N:LINE(COLUMN)
        const size_t b = digits(log, a + 1, line);
        if (b > a + 1 && b < log.size() && log[b] == '(') {
          const size_t c = digits(log, b + 1, col);
          if (c > b + 1 && c < log.size() && log[c] == ')') {
            out += path + ":" + std::to_string(line);
            i = c + 1;
            continue;
          }
        }
      } else if (log[a] == '(') {  // NVIDIA: N(LINE)
        const size_t b = digits(log, a + 1, line);
        if (b > a + 1 && b < log.size() && log[b] == ')') {
          out += path + ":" + std::to_string(line);
          i = b + 1;
          continue;
        }
      }
    }
    out += log[i++];
  }
  return out;
}

}  // namespace microsim::shaders

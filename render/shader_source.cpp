#include "render/shader_source.h"

#include <regex>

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

std::string nameLines(const std::string& log, const Stage& s) {
  static const std::regex ref(R"((^|\n|\s)(\d+)(?::(\d+)\(\d+\)|\((\d+)\)))");
  std::string out;
  auto it = log.cbegin();
  for (std::sregex_iterator m(log.begin(), log.end(), ref), end; m != end; ++m) {
    const size_t n = std::stoul((*m)[2].str());
    out.append(it, log.cbegin() + m->position());
    const std::string line = (*m)[3].matched ? (*m)[3].str() : (*m)[4].str();
    out += (*m)[1].str();
    out += n < s.files.size() ? std::string(embedded(s.files[n]).path) + ":" + line : m->str().substr((*m)[1].length());
    it = log.cbegin() + m->position() + m->length();
  }
  out.append(it, log.cend());
  return out;
}

}  // namespace microsim::shaders

// The build's shader check: every program the renderers build (allRecipes()), in every
// variant, assembled as the renderers assemble it but with named #line directives, and
// compiled by glslangValidator (Debian's glslang-tools). A syntax or type error fails
// the build with glslang's message, which names the .glsl file and its line.
//   check_shaders GLSLANG_VALIDATOR OUT_DIR [--replace render/shaders/NAME FILE]
// --replace checks FILE's text in place of that file's (the test that a broken shader
// fails the check, naming its file and line).
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "render/shader_programs.h"

int main(int argc, char** argv) {
  using namespace microsim::shaders;
  if (argc != 3 && argc != 6) {
    std::fprintf(stderr, "usage: check_shaders GLSLANG_VALIDATOR OUT_DIR [--replace render/shaders/NAME FILE]\n");
    return 2;
  }
  const std::string validator = argv[1], dir = argv[2];
  std::string replaced, replacement;
  if (argc == 6) {
    replaced = "#line 1 \"" + std::string(argv[4]) + "\"\n";
    std::ifstream in(argv[5]);
    if (!in) {
      std::fprintf(stderr, "check_shaders: cannot read %s\n", argv[5]);
      return 2;
    }
    std::stringstream ss;
    ss << in.rdbuf();
    replacement = ss.str();
  }
  // The named file's text in an assembled stage, from its #line to the next file's.
  const auto substitute = [&](std::string text) {
    const size_t at = replaced.empty() ? std::string::npos : text.find(replaced);
    if (at == std::string::npos) return text;
    const size_t from = at + replaced.size(), to = text.find("#line 1 \"", from);
    return text.replace(from, (to == std::string::npos ? text.size() : to) - from, replacement);
  };
  std::set<std::string> seen;
  int checked = 0, failed = 0;
  for (const Recipe& r : allRecipes()) {
    for (const auto& [stage, ext] : {std::pair{&r.vertex, "vert"}, std::pair{&r.fragment, "frag"}}) {
      const std::string text = substitute(assemble(*stage, Lines::kNamed));
      if (!seen.insert(text).second) continue;
      const std::string file = dir + "/" + std::to_string(checked++) + "." + ext;
      std::ofstream(file) << text;
      const std::string log = file + ".log";
      const int rc = std::system(("'" + validator + "' '" + file + "' > '" + log + "' 2>&1").c_str());
      if (rc != 0) {
        ++failed;
        std::ifstream in(log);
        std::string line;
        std::fprintf(stderr, "check_shaders: the %s program's %s shader (%s) does not compile:\n", r.name, ext, file.c_str());
        while (std::getline(in, line))
          if (line.find("ERROR") != std::string::npos || line.find("WARNING") != std::string::npos) std::fprintf(stderr, "  %s\n", line.c_str());
      }
    }
  }
  std::printf("check_shaders: %d shader texts, %d failed\n", checked, failed);
  return failed == 0 ? 0 : 1;
}

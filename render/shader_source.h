#pragma once
// A GL program's stages assembled from the GLSL files in render/shaders/ (embedded at
// build time, render/shader_files.h): "#version 450 core", the variant's #defines, then
// each file after a #line directive, so that a driver's error names the file and the
// line in it (nameLines), and glslangValidator checks the same text in the build
// (render/shaders/check_shaders.cpp). Setup time: allocates; no GL.
#include <bitset>
#include <optional>
#include <string>
#include <vector>

#include "render/shader_files.h"

namespace microsim::shaders {

// What a volume shader is compiled for; each is a #define the GLSL reads with #if.
struct Variant {
  enum Flag : size_t { kShading, kPreint, kLabels, kLod, kPaged, kFlagCount };
  std::bitset<kFlagCount> flags;
  int border = -1;  // a proxy shader's atlas border in voxels (MS_BORDER, with MS_PAGED); -1: not a proxy shader
  Variant& set(Flag f, bool on = true) {
    flags.set(f, on);
    return *this;
  }
};

// One stage's files, in order, and the variant they are compiled for (none: no defines).
struct Stage {
  std::vector<File> files;
  std::optional<Variant> variant;
};
struct Recipe {
  const char* name;  // for errors: "dense, lit"
  Stage vertex, fragment;
};

enum class Lines {
  kNumbered,  // "#line 1 N", N the file's place in the stage: what every GL driver reads
  kNamed,     // "#line 1 \"render/shaders/x.frag\"" (GL_GOOGLE_cpp_style_line_directive): for glslangValidator
};
std::string assemble(const Stage& s, Lines lines = Lines::kNumbered);

// A driver's info log with each source-string reference ("2:14(3): error" as Mesa
// writes it, "2(14) : error" as NVIDIA's does) named as the file and line: "render/shaders/octant.frag:14".
std::string nameLines(const std::string& log, const Stage& s);

}  // namespace microsim::shaders

// The shaders as files: a program's stage is "#version", its variant's #defines and each
// file after a #line directive, in the recipe's order; a driver's log names the file and
// the line. (The build's glslangValidator check covers every recipe's compiling.)
#include <gtest/gtest.h>

#include <utility>
#include <vector>

#include <cstddef>
#include <string>

#include "render/gl_util.h"
#include "render/shader_programs.h"
#include "render/view_block.h"
#include "render/shaders/bindings.h"
#include "tests/gl_test_support.h"

namespace microsim::shaders {
namespace {

size_t at(const std::string& text, const std::string& what) {
  const size_t p = text.find(what);
  EXPECT_NE(p, std::string::npos) << "no '" << what << "' in:\n" << text.substr(0, 400);
  return p;
}

TEST(ShaderSource, AStageIsTheVersionTheVariantsDefinesAndEachFileAfterItsLineDirective) {
  const Recipe r = proxyRecipe(true, 1, true, false, true);
  const std::string fs = assemble(r.fragment);
  EXPECT_EQ(fs.rfind("#version 450 core\n", 0), 0u);
  EXPECT_LT(at(fs, "#define MS_SHADING 1\n"), at(fs, "#line 1 0\n"));
  at(fs, std::string("#line 1 0\n") + embedded(File::kBindingsH).text);  // the units' names first,
  at(fs, std::string("#line 1 1\n") + embedded(File::kViewBlock).text);  // then the view block
  at(fs, "#define MS_PREINT 0\n");
  at(fs, "#define MS_LABELS 1\n");
  at(fs, "#define MS_PAGED 0\n");
  at(fs, "#define MS_BORDER 1\n");
  // Then the prelude, the proxies' prelude and the region shader, each whole.
  const size_t prelude = at(fs, std::string("#line 1 2\n") + embedded(File::kVolumePrelude).text);
  const size_t proxy = at(fs, std::string("#line 1 3\n") + embedded(File::kProxyPrelude).text);
  const size_t region = at(fs, std::string("#line 1 4\n") + embedded(File::kRegionFrag).text);
  EXPECT_LT(prelude, proxy);
  EXPECT_LT(proxy, region);
  EXPECT_EQ(fs.find("#version", 1), std::string::npos) << "one #version, the first line";
  // Not a proxy shader: no border, no paging; a plain program: no defines at all.
  const std::string dense = assemble(denseRecipe(false, true, false, true).fragment);
  EXPECT_EQ(dense.find("MS_BORDER"), std::string::npos);
  EXPECT_EQ(dense.find("MS_PAGED"), std::string::npos);
  at(dense, "#define MS_PREINT 1\n");
  at(dense, "#define MS_LOD 1\n");
  const std::string instrument = assemble(instrumentRecipe().fragment);
  EXPECT_EQ(instrument.find("#define MS_"), instrument.find("#define MS_BINDINGS_H")) << "only the units' names";
  // For glslangValidator, the same lines name their files.
  const std::string named = assemble(r.fragment, Lines::kNamed);
  at(named, "#line 1 \"render/shaders/region.frag\"\n");
  at(named, "#extension GL_GOOGLE_cpp_style_line_directive : require\n");
}

TEST(ShaderSource, ADriversLogNamesTheFileAndTheLine) {
  const Stage s = proxyRecipe(false, 0, false, true, true).fragment;
  // Mesa: "N:LINE(COLUMN): error: ...", N the source string (#line's second number).
  EXPECT_EQ(nameLines("2:12(5): error: `x' undeclared\n4:7(1): error: syntax error", s),
            "render/shaders/volume_prelude.glsl:12: error: `x' undeclared\nrender/shaders/octant.frag:7: error: syntax error");
  // NVIDIA: "N(LINE) : error C1008: ...".
  EXPECT_EQ(nameLines("3(40) : error C1008: undefined variable \"y\"", s),
            "render/shaders/proxy_prelude.glsl:40 : error C1008: undefined variable \"y\"");
  // A source string the stage does not have is left as the driver wrote it.
  EXPECT_EQ(nameLines("9:3(1): error: z", s), "9:3(1): error: z");
}

TEST(ShaderSource, EveryRecipeNamesOnlyFilesThatAreEmbedded) {
  size_t n = 0;
  for (const Recipe& r : allRecipes()) {
    for (const Stage* st : {&r.vertex, &r.fragment})
      for (File f : st->files) {
        ASSERT_LT(size_t(f), size_t(File::kCount));
        EXPECT_EQ(std::string(embedded(f).path).rfind("render/shaders/", 0), 0u);
        EXPECT_GT(std::string(embedded(f).text).size(), 20u);
      }
    ++n;
  }
  EXPECT_EQ(n, 5u + 16u + 8u + 32u);  // the plain five; dense 16; naive 8; octant and region 16 each
}

// The view block as the driver lays it out (std140) is ViewBlockData's layout, member
// by member: C++ writes the bytes each volume program reads.
TEST(ShaderSource, TheViewBlockIsLaidOutAsTheDriverReadsIt) {
  test::glContext();
  const GLuint p = gl::program(denseRecipe(true, false, true, false));
  const GLuint block = glGetProgramResourceIndex(p, GL_UNIFORM_BLOCK, "ViewBlock");
  ASSERT_NE(block, GL_INVALID_INDEX);
  GLint size = 0, binding = -1;
  const GLenum props[] = {GL_BUFFER_DATA_SIZE, GL_BUFFER_BINDING};
  GLint vals[2];
  glGetProgramResourceiv(p, GL_UNIFORM_BLOCK, block, 2, props, 2, nullptr, vals);
  size = vals[0];
  binding = vals[1];
  EXPECT_EQ(size_t(size), sizeof(ViewBlockData));
  EXPECT_EQ(binding, MS_BLOCK_VIEW);
  const struct {
    const char* name;
    size_t offset;
  } members[] = {{"u_view_proj", offsetof(ViewBlockData, view_proj)}, {"u_eye", offsetof(ViewBlockData, eye)},
                 {"u_tan_half_fov", offsetof(ViewBlockData, tan_half_fov)}, {"u_right", offsetof(ViewBlockData, right)},
                 {"u_aspect", offsetof(ViewBlockData, aspect)}, {"u_up", offsetof(ViewBlockData, up)},
                 {"u_ortho_half_h", offsetof(ViewBlockData, ortho_half_h)}, {"u_forward", offsetof(ViewBlockData, forward)},
                 {"u_near", offsetof(ViewBlockData, near_mm)}, {"u_spacing", offsetof(ViewBlockData, spacing_mm)},
                 {"u_step", offsetof(ViewBlockData, step_mm)}, {"u_light", offsetof(ViewBlockData, light)},
                 {"u_perspective", offsetof(ViewBlockData, perspective)}, {"u_viewport", offsetof(ViewBlockData, viewport)},
                 {"u_coaxial", offsetof(ViewBlockData, coaxial)}};
  for (const auto& m : members) {
    const GLuint i = glGetProgramResourceIndex(p, GL_UNIFORM, m.name);
    ASSERT_NE(i, GL_INVALID_INDEX) << m.name;
    const GLenum prop = GL_OFFSET;
    GLint offset = -1;
    glGetProgramResourceiv(p, GL_UNIFORM, i, 1, &prop, 1, nullptr, &offset);
    EXPECT_EQ(size_t(offset), m.offset) << m.name;
  }
  glDeleteProgram(p);
}

// So is the volume block: each backend's figures where its program reads them.
TEST(ShaderSource, TheVolumeBlockIsLaidOutAsTheDriverReadsIt) {
  test::glContext();
  const struct {
    GLuint program;
    std::vector<std::pair<const char*, size_t>> members;
  } programs[] = {
      {gl::program(denseRecipe(true, true, true, true)),
       {{"u_dims", offsetof(VolumeBlockData, dims)}, {"u_voxel_mm", offsetof(VolumeBlockData, voxel_mm)},
        {"u_texels", offsetof(VolumeBlockData, texels)}, {"u_min_lod", offsetof(VolumeBlockData, min_lod)},
        {"u_max_lod", offsetof(VolumeBlockData, max_lod)}, {"u_level_rows", offsetof(VolumeBlockData, level_rows)},
        {"u_from_near", offsetof(VolumeBlockData, from_near)}, {"u_has_fluid", offsetof(VolumeBlockData, has_fluid)}}},
      {gl::program(proxyRecipe(true, 0, false, true, true)),
       {{"u_atlas_size", offsetof(VolumeBlockData, atlas_size)}, {"u_slot_edge", offsetof(VolumeBlockData, slot_edge)},
        {"u_cells_axis", offsetof(VolumeBlockData, cells_axis)}, {"u_brick_edge", offsetof(VolumeBlockData, brick_edge)}}},
      {gl::program(naiveRecipe(false, false, true)),
       {{"u_early_termination", offsetof(VolumeBlockData, early_termination)}}},
  };
  for (const auto& pr : programs) {
    const GLuint block = glGetProgramResourceIndex(pr.program, GL_UNIFORM_BLOCK, "VolumeBlock");
    ASSERT_NE(block, GL_INVALID_INDEX);
    const GLenum props[] = {GL_BUFFER_DATA_SIZE, GL_BUFFER_BINDING};
    GLint vals[2] = {-1, -1};
    glGetProgramResourceiv(pr.program, GL_UNIFORM_BLOCK, block, 2, props, 2, nullptr, vals);
    EXPECT_EQ(size_t(vals[0]), sizeof(VolumeBlockData));
    EXPECT_EQ(vals[1], MS_BLOCK_VOLUME);
    for (const auto& [name, offset] : pr.members) {
      const GLuint i = glGetProgramResourceIndex(pr.program, GL_UNIFORM, name);
      ASSERT_NE(i, GL_INVALID_INDEX) << name;
      const GLenum prop = GL_OFFSET;
      GLint got = -1;
      glGetProgramResourceiv(pr.program, GL_UNIFORM, i, 1, &prop, 1, nullptr, &got);
      EXPECT_EQ(size_t(got), offset) << name;
    }
    // No volume figure is left a plain uniform, looked up by name at each draw: what is
    // outside a block is a sampler.
    GLint count = 0;
    glGetProgramInterfaceiv(pr.program, GL_UNIFORM, GL_ACTIVE_RESOURCES, &count);
    for (GLint i = 0; i < count; ++i) {
      const GLenum props2[] = {GL_BLOCK_INDEX, GL_TYPE};
      GLint got[2] = {-1, 0};
      glGetProgramResourceiv(pr.program, GL_UNIFORM, GLuint(i), 2, props2, 2, nullptr, got);
      char name[64] = {};
      glGetProgramResourceName(pr.program, GL_UNIFORM, GLuint(i), sizeof name, nullptr, name);
      const GLenum t = GLenum(got[1]);
      const bool figure = t == GL_FLOAT || t == GL_FLOAT_VEC2 || t == GL_FLOAT_VEC3 || t == GL_FLOAT_VEC4 || t == GL_INT ||
                          t == GL_INT_VEC2 || t == GL_INT_VEC3 || t == GL_UNSIGNED_INT || t == GL_FLOAT_MAT4;
      EXPECT_TRUE(got[0] >= 0 || !figure) << name << " is a plain uniform";
    }
    glDeleteProgram(pr.program);
  }
}

}  // namespace
}  // namespace microsim::shaders

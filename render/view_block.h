#pragma once
// The volume programs' per-draw view (render/shaders/view_block.glsl) as one std140
// uniform buffer at binding MS_BLOCK_VIEW, written once a draw instead of a dozen
// uniforms looked up by name. ViewBlockData mirrors the GLSL block byte for byte (the
// static_asserts here, and a test against the driver's own offsets). Render thread (GL).
#include <glm/glm.hpp>

#include <cstddef>
#include <cstdint>

#include "render/camera.h"
#include "render/gl_util.h"
#include "render/lighting.h"
#include "render/shaders/bindings.h"

namespace microsim {

struct ViewBlockData {
  glm::mat4 view_proj;
  glm::vec3 eye;
  float tan_half_fov;
  glm::vec3 right;
  float aspect;
  glm::vec3 up;
  float ortho_half_h;
  glm::vec3 forward;
  float near_mm;
  glm::vec3 spacing_mm;
  float step_mm;
  glm::vec3 light;
  int32_t perspective;
  glm::vec2 viewport;
  int32_t coaxial;
  int32_t pad_;  // std140 rounds a block up to 16 bytes
};
static_assert(offsetof(ViewBlockData, eye) == 64 && offsetof(ViewBlockData, right) == 80 && offsetof(ViewBlockData, up) == 96 &&
              offsetof(ViewBlockData, forward) == 112 && offsetof(ViewBlockData, spacing_mm) == 128 &&
              offsetof(ViewBlockData, light) == 144 && offsetof(ViewBlockData, perspective) == 156 &&
              offsetof(ViewBlockData, viewport) == 160 && offsetof(ViewBlockData, coaxial) == 168 && sizeof(ViewBlockData) == 176,
              "ViewBlockData must match render/shaders/view_block.glsl's std140 layout");

// What a draw of `cam` over a viewport of w x h pixels, stepping step_mm through voxels
// of spacing_mm, under `light`, writes. Any thread; no GL, no allocation.
ViewBlockData viewBlockOf(const Camera& cam, double step_mm, glm::dvec3 spacing_mm, int w, int h, const Lighting& light) noexcept;

// The volume's own per-draw figures (render/shaders/view_block.glsl's VolumeBlock), as
// its backend writes them: dense, atlas or naive, each its own members, the rest 0.
struct VolumeBlockData {
  glm::vec3 dims{0.0f};
  float voxel_mm = 0.0f;
  glm::vec3 texels{0.0f};
  float min_lod = 0.0f;
  glm::vec3 atlas_size{0.0f};
  float max_lod = 0.0f;
  float level_rows = 0.0f;
  int32_t from_near = 0, has_fluid = 0, early_termination = 0;
  int32_t slot_edge = 0, cells_axis = 0, brick_edge = 0, pad_ = 0;
};
static_assert(offsetof(VolumeBlockData, texels) == 16 && offsetof(VolumeBlockData, atlas_size) == 32 &&
                  offsetof(VolumeBlockData, level_rows) == 48 && offsetof(VolumeBlockData, slot_edge) == 64 &&
                  offsetof(VolumeBlockData, brick_edge) == 72 && sizeof(VolumeBlockData) == 80,
              "VolumeBlockData must match render/shaders/view_block.glsl's std140 layout");

// A uniform buffer of T at binding point kBinding (created on first use). write()
// uploads the data and binds the buffer; render thread, no allocation after the first call.
template <typename T, GLuint kBinding>
class UniformBlock {
 public:
  void write(const T& d) {
    if (!buf_.get()) {
      buf_ = gl::createBuffer();
      glNamedBufferStorage(buf_.get(), GLsizeiptr(sizeof d), nullptr, GL_DYNAMIC_STORAGE_BIT);
    }
    glNamedBufferSubData(buf_.get(), 0, GLsizeiptr(sizeof d), &d);
    glBindBufferBase(GL_UNIFORM_BUFFER, kBinding, buf_.get());
  }

 private:
  gl::Buffer buf_;
};
using ViewBlock = UniformBlock<ViewBlockData, MS_BLOCK_VIEW>;
using VolumeBlock = UniformBlock<VolumeBlockData, MS_BLOCK_VOLUME>;

}  // namespace microsim

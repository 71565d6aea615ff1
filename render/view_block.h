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

// The buffer (created on first use). write() uploads the data and binds the buffer to
// MS_BLOCK_VIEW; render thread, no allocation after the first call.
class ViewBlock {
 public:
  void write(const ViewBlockData& d);

 private:
  gl::Buffer buf_;
};

}  // namespace microsim

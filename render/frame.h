#pragma once
// What both GL volume renderers share: the frame's targets (an RGBA32F colour
// buffer for exact blending, an R32F buffer with each pixel's distance to the nearest
// instrument, a depth buffer), the opaque instrument pass drawn first, the transfer
// function table as a texture, and the ray uniforms. Render thread; GL current.
#include <map>
#include <vector>

#include "render/camera.h"
#include "render/gl_util.h"
#include "render/image.h"
#include "render/instruments.h"
#include "render/transfer_function.h"

namespace microsim {

class FrameTarget {
 public:
  FrameTarget(int width, int height);
  int width() const noexcept { return width_; }
  int height() const noexcept { return height_; }
  // Clears and binds the instrument framebuffer (colour + distance + depth).
  void beginInstruments();
  // Binds the volume framebuffer (colour only) with premultiplied "over" blending.
  void beginVolume();
  GLuint distanceTexture() const noexcept { return tmax_.get(); }
  GLuint colorTexture() const noexcept { return color_.get(); }
  GLuint volumeFramebuffer() const noexcept { return fbo_volume_.get(); }
  // Reads the colour buffer back (over black), row 0 at the top. Waits for the GPU.
  Image read() const;

 private:
  int width_, height_;
  gl::Texture color_, tmax_, depth_;
  gl::Framebuffer fbo_instruments_, fbo_volume_;
};

class InstrumentPass {
 public:
  InstrumentPass();
  void draw(const Camera& cam, const std::vector<Instrument>& instruments, FrameTarget& target);

 private:
  struct GpuMesh {
    gl::Buffer vbo;
    gl::VertexArray vao;
    GLsizei vertices = 0;
  };
  GpuMesh& meshFor(const Mesh* m);
  gl::Program prog_;
  std::map<const Mesh*, GpuMesh> meshes_;
};

class LutTexture {
 public:
  LutTexture();
  void upload(const TransferFunction& tf);
  GLuint get() const noexcept { return tex_.get(); }
  static constexpr size_t kBytes = size_t(TransferFunction::kIntensities) * TransferFunction::kLabels * 16;

 private:
  gl::Texture tex_;
};

// Sets the prelude's uniforms (camera rays, step, opacity correction, spacing) and
// binds the LUT to unit 0 and the distance texture to unit 1.
void setVolumeUniforms(GLuint prog, const Camera& cam, const TransferFunction& tf, double step_mm,
                       glm::dvec3 spacing_mm, const LutTexture& lut, const FrameTarget& target);

// A unit cube as 36 vertices (12 triangles, outward winding), for proxy geometry.
const std::vector<glm::vec3>& unitCube();

}  // namespace microsim

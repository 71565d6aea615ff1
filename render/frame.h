#pragma once
// What both GL volume renderers share: the frame's targets (an RGBA32F colour
// buffer for exact blending, an R32F buffer with each pixel's distance to the nearest
// instrument, a depth buffer), the opaque instrument pass drawn first, the transfer
// function table as a texture, and the ray uniforms. Render thread; GL current.
#include <map>
#include <memory>
#include <span>
#include <vector>

#include "render/camera.h"
#include "render/gl_util.h"
#include "render/view_block.h"
#include "render/image.h"
#include "render/instruments.h"
#include "render/preintegration.h"
#include "render/screen_region.h"
#include "render/transfer_function.h"

namespace microsim {

class FrameTarget {
 public:
  FrameTarget(int width, int height);
  int width() const noexcept { return width_; }
  int height() const noexcept { return height_; }
  // Restricts the next frame to these rectangles (at most Damage::kMax), keeping the
  // pixels outside them from the last frame drawn into this target: an incremental
  // frame. Clears touch only the rectangles; the volume pass's depth mask rejects
  // every other pixel of their bounding box, which is the scissor; the renderers cull
  // octants that meet none of them. An empty span: the whole frame again.
  void setRegions(std::span<const ScreenRect> rects) noexcept;
  std::span<const ScreenRect> regions() const noexcept { return {regions_, size_t(n_regions_)}; }
  // Clears and binds the instrument framebuffer (colour + distance + depth).
  void beginInstruments();
  // Clears and binds the volume framebuffer: premultiplied colour composited front to
  // back ("under"), with a depth buffer that masks pixels already opaque.
  void beginVolume();
  // Marks pixels whose accumulated opacity is saturated so that later octants skip
  // them (early ray termination between batches); leaves the volume pass bound.
  void maskSaturated();
  GLuint distanceTexture() const noexcept { return tmax_.get(); }
  // Clears and binds the ray-bounds target (RG32F, made on first use): per pixel the
  // nearest entry into the visible blocks (r) and minus the farthest exit (g), both
  // kNoBound where no block face was drawn, under GL_MIN blending; render/ray_bounds.h
  // draws into it. Scissored to the regions of an incremental frame.
  static constexpr float kNoBound = 1e30f;
  void beginRayBounds();
  GLuint rayBoundsTexture() const noexcept { return bounds_tex_.get(); }
  // Composites the volume over the instruments into the result texture.
  void resolve();
  GLuint resultFramebuffer() const noexcept { return fbo_result_.get(); }
  GLuint resultTexture() const noexcept { return result_.get(); }  // RGBA32F, after resolve()
  // resolve(), then reads the result back (over black), row 0 at the top.
  Image read();

 private:
  void applyScissor() const noexcept;
  void scissorTo(const ScreenRect& r) const noexcept;
  int width_, height_;
  ScreenRect regions_[Damage::kMax], bounds_;
  int n_regions_ = 0;
  gl::Texture inst_color_, tmax_, inst_depth_, vol_color_, vol_depth_, result_;
  gl::Framebuffer fbo_inst_, fbo_vol_, fbo_mask_, fbo_result_;
  gl::Texture bounds_tex_;
  gl::Framebuffer fbo_bounds_;
  gl::Program mask_prog_, resolve_prog_;
  gl::VertexArray empty_vao_;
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
  GLint u_model_ = -1, u_color_ = -1;  // per instrument; the camera is the view block's
  ViewBlock view_;
  std::map<const Mesh*, GpuMesh> meshes_;
};

// The transfer function as a texture: intensity across, one row per label (RGBA32F).
// A volume without labels has only label 0, so it holds that row alone (4 KB, not 1 MB).
class LutTexture {
  static constexpr size_t kMaterialBytes = size_t(TransferFunction::kLabels) * 16;

 public:
  explicit LutTexture(bool labels);
  // Uploads tf corrected for step_mm; skipped when neither changed since the last call.
  void upload(const TransferFunction& tf, double step_mm);
  GLuint get() const noexcept { return tex_.get(); }
  // Per label: ambient, diffuse, specular, shininess (lit programs read it).
  GLuint materials() const noexcept { return materials_.get(); }
  size_t bytes() const noexcept { return bytesFor(rows_ > 1); }
  static constexpr size_t bytesFor(bool labels) noexcept {
    return size_t(TransferFunction::kIntensities) * size_t(labels ? TransferFunction::kLabels : 1) * 16 + kMaterialBytes;
  }

 private:
  int rows_;
  gl::Texture tex_, materials_;
  uint64_t version_ = 0;
  double step_mm_ = 0.0;
};

// The pre-integration table (render/preintegration.h) as a 2D array texture (RGBA32F,
// kSize x kSize per row, linear), with the label -> row table (256 x 1, R8UI). Made on
// the first upload; grows when a transfer function needs more rows.
class PreintTexture {
 public:
  // Rebuilds and sends the tables for tf corrected for step_mm, when either changed
  // since the last call (about 15 ms per label style not already in the last table).
  // `levels` > 1 (level of detail): also the tables for steps of step_mm * 2^l for each
  // level l below `levels`, stacked level by level (layer l * rows() + row); the tables
  // held are kept while a call asks for no more levels than they have.
  void upload(const TransferFunction& tf, double step_mm, bool labels, int levels = 1);
  // Binds the table, its rows and its depth to their units (MS_UNIT_PREINT,
  // MS_UNIT_PREINT_ROWS, MS_UNIT_PREINT_DEPTH: render/shaders/bindings.h).
  void bind() const;
  int rows() const noexcept { return rows_; }  // per level
  int levels() const noexcept { return levels_; }
  size_t bytes() const noexcept { return size_t(rows_) * size_t(levels_) * 256 * 256 * 20 + 256; }

 private:
  std::vector<std::unique_ptr<PreintegrationTable>> last_;  // per level: what the rows of the next build may copy
  gl::Texture table_, depth_, rows_tex_;
  int rows_ = 0, levels_ = 0, capacity_ = 0;
  uint64_t version_ = 0;
  double step_mm_ = 0.0;
  bool labels_ = false;
};

// Writes the volume programs' view block (render/view_block.h: camera rays, step,
// spacing, light), uploads the LUT corrected for the step when needed and binds it, the
// distance texture and, for a lit draw, the materials to their units.
void setVolumeUniforms(ViewBlock& view, const Camera& cam, const TransferFunction& tf, double step_mm,
                       glm::dvec3 spacing_mm, LutTexture& lut, const FrameTarget& target, const Lighting& light);

// A unit cube as 36 vertices (12 triangles, outward winding), for proxy geometry.
const std::vector<glm::vec3>& unitCube();

}  // namespace microsim

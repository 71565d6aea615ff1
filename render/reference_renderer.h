#pragma once
// An independent CPU ray caster over the dense (decoded) volume, written for clarity
// rather than speed: the judge of the GL renderers' pictures. Same camera, transfer
// function, sample positions (t = (k + phase) * step along each ray, render/sample_phase.h), opacity
// correction and instruments as the GL path. Setup/test use; allocates.
#include <vector>

#include "render/camera.h"
#include "render/image.h"
#include "render/instruments.h"
#include "render/lighting.h"
#include "render/preintegration.h"
#include "render/transfer_function.h"
#include "scene/llo.h"

namespace microsim {

class ReferenceRenderer {
 public:
  explicit ReferenceRenderer(const Llo& llo);
  // step_mm: sample spacing along rays [mm]; light: gradient lighting as the GL
  // renderers do it (render/lighting.h), off by default; classification: each sample
  // alone, or each segment between samples from the same table the GL renderers read
  // (render/preintegration.h); stencil: how lit samples differentiate the field, as
  // the renderer judged does (render/lighting.h).
  Image render(const Camera& cam, const TransferFunction& tf, const std::vector<Instrument>& instruments,
               double step_mm, const Lighting& light = {}, Classification classification = Classification::kPost,
               GradientStencil stencil = GradientStencil::kCentral) const;

 private:
  float sample(glm::dvec3 p_vox) const noexcept;
  glm::dvec3 gradientMm(glm::dvec3 p_vox, GradientStencil stencil) const noexcept;  // [intensity per mm]
  uint8_t label(glm::dvec3 p_vox) const noexcept;
  int edge_ = 0;
  glm::dvec3 spacing_{1.0};
  std::vector<uint8_t> samples_, labels_;
};

}  // namespace microsim

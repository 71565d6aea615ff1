#pragma once
// Pre-integrated classification (Engel, Kraus and Ertl 2001): instead of classifying
// each sample, a ray composites each segment between two successive samples, from a
// table of what a linear ramp of intensity from the front sample's value to the back
// one's gives over one step. A sharp opacity ramp crossed between two samples then
// counts as much wherever the samples fall, so the fixed steps leave neither rings nor
// the noise a per-pixel phase turns them into.
//
// Each entry splits its segment into kParts pieces in depth order. A piece's opacity is
// exact for the piecewise-linear extinction (the integral of the extinction over an
// intensity ramp is the difference of its antiderivative over the ramp's width); its
// colour is the extinction-weighted mean over the piece. A constant segment gives the
// point classification corrected for the step, as post-classification does.
// Lit, a segment is shaded at the depth where it deposits its opacity (a second table:
// the contribution-weighted mean depth of its pieces, 0 at the front sample, 1 at the
// back one), so that a surface crossed between two samples is lit where it lies.
// One table row per distinct label style (labels that classify alike share one); a
// segment takes the label of its back sample. No GL; the GL renderers and the CPU
// reference read the same table, bilinearly, so they agree. Setup time; allocates.
#include <array>
#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

#include "render/transfer_function.h"

namespace microsim {

// How a ray classifies: each sample alone (post-classification) or each segment
// between samples (pre-integrated).
enum class Classification { kPost, kPre };
const char* classificationName(Classification c) noexcept;  // "post", "pre"

class PreintegrationTable {
 public:
  static constexpr int kSize = TransferFunction::kIntensities;
  static constexpr int kParts = 8;
  // From `tf` corrected for steps of step_mm; `labels` false: label 0's row alone.
  // Rows that classify as a row of `previous` (built for the same step) are copied from
  // it, and rows that are transparent throughout need no integration, so hiding or
  // showing a tissue rebuilds in a few milliseconds rather than a hundred.
  PreintegrationTable(const TransferFunction& tf, double step_mm, bool labels,
                      const PreintegrationTable* previous = nullptr);
  // Rows integrated (not copied, not transparent) when this table was built.
  int rowsIntegrated() const noexcept { return integrated_; }

  int rows() const noexcept { return rows_; }
  uint8_t rowOf(uint8_t label) const noexcept { return row_of_[label]; }
  const std::array<uint8_t, 256>& rowTable() const noexcept { return row_of_; }
  // Premultiplied RGBA of the segment from front value sf to back value sb (0-255),
  // bilinear between integer entries, as a GL linear fetch at ((s + 0.5) / 256) reads.
  glm::vec4 lookup(float sf, float sb, uint8_t label) const noexcept;
  // Where in the segment its opacity is deposited: 0 at the front sample, 1 at the
  // back (bilinear, as lookup()).
  float lookupDepth(float sf, float sb, uint8_t label) const noexcept;
  // A whole segment as the shaders composite it (preintSegment() in render/shaders/volume_prelude.glsl):
  // from the front sample (value sf, label lf, at pf [voxels]) to the back one (sb, lb),
  // dstep the step [voxels]. With `labels`, where lf and lb differ the segment splits
  // where the ray leaves the front sample's voxel, each part in its own label.
  struct Segment {
    glm::vec4 c;     // straight colour, opacity
    double depth;    // where it deposits its opacity: 0 front, 1 back
    uint8_t label;   // the label that gives most of it (its material shades it)
  };
  Segment segment(float sf, float sb, uint8_t lf, uint8_t lb, glm::dvec3 pf, glm::dvec3 dstep,
                  bool labels) const noexcept;
  // rows() tables of kSize x kSize entries, sf across (fastest), sb down.
  const std::vector<glm::vec4>& data() const noexcept { return data_; }
  const std::vector<float>& depths() const noexcept { return depth_; }

 private:
  glm::vec4 entry(int row, int sf, int sb) const noexcept {
    return data_[(size_t(row) * kSize + size_t(sb)) * kSize + size_t(sf)];
  }
  int rows_ = 0, integrated_ = 0;
  double step_mm_ = 0.0;
  std::vector<glm::vec4> source_;  // per row: the corrected classification it integrates
  std::array<uint8_t, 256> row_of_{};
  std::vector<glm::vec4> data_;
  std::vector<float> depth_;
};

}  // namespace microsim

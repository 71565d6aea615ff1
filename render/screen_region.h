#pragma once
// Where on screen something can change: the damage rectangle of an incremental frame.
// With the camera and transfer function unchanged, a cut changes pixels only where the
// changed octants project, and a moving tool only where it was and where it is; the
// rest of the last frame stays valid, so the renderer redraws just that rectangle
// (scissored, with octants outside it culled). Plain maths: any thread, no GL, no
// allocation.
#include <glm/glm.hpp>

#include "render/camera.h"
#include "render/instruments.h"
#include "scene/cutting.h"
#include "scene/llo.h"

namespace microsim {

// A pixel rectangle [x0, x1) x [y0, y1), origin bottom-left (GL window coordinates).
struct ScreenRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool empty() const noexcept { return x1 <= x0 || y1 <= y0; }
  long long area() const noexcept { return empty() ? 0 : (long long)(x1 - x0) * (y1 - y0); }
};

// The pixels a world box [mm] can cover in cam's image, padded by pad_px and clipped
// to the image: none (an empty rectangle) when the whole box lies outside one plane of
// the view's frustum, behind the eye included; false when it cannot be bounded that
// way (it straddles the eye plane of a perspective camera): redraw everything then.
[[nodiscard]] bool projectBox(const Camera& cam, const glm::dvec3& lo_mm, const glm::dvec3& hi_mm, int pad_px,
                              ScreenRect& out) noexcept;

ScreenRect unite(const ScreenRect& a, const ScreenRect& b) noexcept;

// Damaged pixels as a few rectangles (a tool shaft across the view and a cut far from
// it stay apart), or the whole frame. Overlapping rectangles merge; past kMax the
// pair whose union grows least merges.
class Damage {
 public:
  static constexpr int kMax = 8;
  void addFull() noexcept { full_ = true; }
  void add(const ScreenRect& r) noexcept;
  // Adds the box's rectangle, or the whole frame when it cannot be bounded.
  void addBox(const Camera& cam, const glm::dvec3& lo_mm, const glm::dvec3& hi_mm, int pad_px) noexcept;
  bool full() const noexcept { return full_; }
  bool empty() const noexcept { return !full_ && n_ == 0; }
  int count() const noexcept { return n_; }
  const ScreenRect* rects() const noexcept { return rects_; }
  long long area() const noexcept;  // of the rectangles (they do not overlap... much)

 private:
  void mergeOverlaps() noexcept;
  bool full_ = false;
  ScreenRect rects_[kMax];
  int n_ = 0;
};

// Damage from a cut: its sphere's box, and the boxes of the leaves it turned from
// mean-only into voxel bricks (drawn in closed form before, sampled now), each padded
// by one voxel, the reach of trilinear filtering. (Splitting a mean leaf into mean
// children does not change the picture: the closed form composes exactly.)
void addCutDamage(Damage& d, const Camera& cam, const Llo& llo, const CutRecord& cut) noexcept;
void addConvertedDamage(Damage& d, const Camera& cam, const Llo& llo, const CutChanges& changes) noexcept;
// Damage from instruments: the projected oriented bounding box of each mesh.
void addInstrumentDamage(Damage& d, const Camera& cam, const std::vector<Instrument>& instruments) noexcept;

}  // namespace microsim

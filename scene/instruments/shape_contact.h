#pragma once
// Contact over an instrument's shape: a god-object (Zilles and Salisbury's proxy, in
// Ruspini's sphere form) made of the tip's sphere and the shaft's capsule, held outside
// the tissue while the device goes where the hand puts it.
//
// The tissue is the iso-surface 1/2 of a trilinear occupancy field over the voxels: the
// scan's smoothed occupancy (scene/instruments/contact_field.h: above 1/2 in every solid
// voxel, below it elsewhere, shaped between them so that a voxelised slope is felt as a
// slope), times the material a solid voxel has left (scene/instruments/wear.h), and 0
// where an instrument has taken a voxel away: a surface that is continuous across voxel
// faces and that recedes smoothly as a drill wears it. The shape
// is a point shell (VOXEL-MAN's, Petersik et al. 2003) over the tip sphere and the
// shaft's cylinder; the tip touches every solid tissue, the shaft only rigid ones (bone:
// a shaft cannot go through the skull, but brain yields to it). The tip's points inside
// the shaft (a tube as wide as its tip) are left out: they are not on the shape's surface.
//
// The shaft's rings stay at fixed places along its line in the scene as the tool slides
// along it (a lattice at each band's pitch), and its points push square to the axis: a
// cylinder drawn along its own axis sweeps only itself, so only friction holds it back,
// not the voxels' steps of a wall beside it. A tube as wide as its tip has its rings a
// voxel apart over the first 10 mm (a bone rim's lip slipped in between sparser ones and
// held the aspirator in the craniotomy), two voxels to 30 mm, sparser beyond; a shaft
// thinner than its tip, evenly as the points allow.
//
// Each tick the proxy moves towards the device in steps of a quarter voxel; a step
// that would overlap tissue is bisected to the surface, and the rest of the motion is
// projected onto the contact plane (up to two planes: a crease) and slid along it, as
// far as Coulomb friction lets it (the proxy stays inside the friction cone about the
// device). A slide stopped at once by a step of the surface (the tip's points, carried
// with the tool, meet the voxels' ripple along a wall) climbs it, once a tick: lifted off
// the plane by at most an eighth of a voxel, the shape passes over, and the walk back to
// the device presses it onto the surface beyond. The force is the stiffness times the
// shape's penetration, proxy minus device (along the contact normal on a frictionless
// surface), plus damping along the normal that never turns the force into the tissue.
// The shaft's axis is a god-object too: it turns towards the device's axis (6-DoF
// devices) only as far as bone lets it, and the turn it is held off adds the spring at
// the shaft's contact.
//
// A shape that starts (or is reset) inside tissue is "embedded": the proxy follows the
// device with zero force until the shape is out, so a start inside tissue never traps
// the tool. Soft tissue pressed harder than its yield_n (scene/tissue.h) gives way: the
// tip has "pierced" it, and only rigid tissue stops the shape until the tip is clear of
// soft tissue again (what it is in still counts as touched, for the aspirator's mouth).
//
// update() is noexcept, allocation-free and bounded: at most kMaxShapeTests shape
// tests of at most kMaxShellPoints + kMaxShaftPoints trilinear lookups each. Haptic
// thread (or replay).
#include <array>
#include <cstdint>
#include <glm/glm.hpp>

#include "scene/instruments/contact_field.h"
#include "scene/llo.h"
#include "scene/tissue.h"

namespace microsim {

struct ContactShape {
  double tip_radius_mm = 2.0;
  double shaft_radius_mm = 0.0;  // 0: the shaft does not touch
  double shaft_length_mm = 0.0;  // from the tip's centre towards the handle
};

struct ContactParams {
  double max_stiffness_n_per_mm = 3.0;  // the device's limit: tissue stiffness is capped to it (stability)
};

struct ContactResult {
  glm::dvec3 proxy_mm{0.0};       // the tip's centre, held outside tissue
  glm::dvec3 force_n{0.0};        // spring and damper, unclamped (the loop clamps to the device)
  glm::dvec3 normal{0.0};         // outward unit normal of the contact (0 when none)
  double penetration_mm = 0.0;    // (proxy - device) . normal
  double normal_force_n = 0.0;    // force_n . normal (>= 0)
  bool in_contact = false;
  bool tip_contact = false;       // the tip touches (what cuts)
  bool shaft_contact = false;     // the shaft touches rigid tissue
  bool embedded = false;          // started inside tissue: zero force until out
  bool pierced = false;           // in soft tissue that gave way: only bone stops the tool until it is out
  bool gave_way = false;          // this tick the soft tissue under the tip yielded (the force falls)
  glm::dvec3 proxy_axis{0.0, 0.0, 1.0};  // the shaft's god-object: the device's axis as far as bone lets it turn
  double turn_mm = 0.0;           // how far the shaft's contact is held off the device's axis
  uint8_t label = 0;              // the tissue touched (the tip's first)
};

inline constexpr int kMaxShellPoints = 256;  // the tip's
inline constexpr int kMaxShaftPoints = 384;  // the shaft's, at most
inline constexpr int kMaxShapeTests = 48;    // per update

class ShapeContact {
 public:
  // Setup: builds the contact field of `llo` as it is now (allocates 2 bytes a voxel).
  ShapeContact(const Llo& llo, const TissueTable& tissues, ContactParams params);
  // The instrument in hand (setup or haptic thread: noexcept, no allocation).
  void setShape(const ContactShape& shape) noexcept;
  // The worn voxels' material (setup; may be null: every solid voxel is whole).
  void useMaterial(const class MaterialField* material) noexcept { material_ = material; }
  const ContactShape& shape() const noexcept { return shape_; }
  // Puts the proxy at the device; the shape is embedded when it overlaps tissue there.
  void reset(glm::dvec3 position_mm, glm::dvec3 axis) noexcept;
  // device position and velocity, scene frame [mm, mm/s]; axis: unit, from the tip
  // towards the handle (the device's orientation, or the microscope's for a 3-DoF one).
  ContactResult update(glm::dvec3 device_mm, glm::dvec3 device_velocity_mm_s, glm::dvec3 axis) noexcept;

  // The shape with its tip at c overlaps no tissue it collides with (bone alone while pierced).
  bool clear(glm::dvec3 c) const noexcept;
  // The tissue properties about a point, summed with the trilinear weights of the solid
  // voxels there (so that each sum over the occupancy is their blend).
  struct Mix {
    double weight = 0.0;  // the solid voxels' share of the occupancy (air shapes the surface but has no properties)
    glm::dvec3 gradient{0.0};  // of the occupancy [1/mm]: into the tissue
    double stiffness = 0.0, damping = 0.0, friction = 0.0;
  };
  // Trilinear occupancy at p [mm]: 0 outside tissue, 1 inside; rigid_only counts bone
  // alone. label: the solid voxel of the largest weight; mix: the properties' sums.
  double occupancy(glm::dvec3 p_mm, bool rigid_only, uint8_t* label = nullptr, Mix* mix = nullptr) const noexcept;
  int tipPoints() const noexcept { return tip_n_; }
  int shaftPoints() const noexcept { return shaft_n_; }

 private:
  // The touching points of one part of the shape (the tip, or the shaft), weighted by
  // occupancy: their outward directions (minus: the part's normal) and their tissues'
  // properties (so that a contact across a tissue boundary, skin to bone, stiffens
  // smoothly, not in one tick).
  struct Part {
    glm::dvec3 push{0.0};
    double weight = 0.0, stiffness = 0.0, damping = 0.0, friction = 0.0;
    uint8_t label = 0;
    bool touched = false;
    void add(glm::dvec3 dir, double phi, const Mix& m, double w) noexcept {
      push += dir * (phi * w);
      weight += m.weight * w;
      stiffness += m.stiffness * w;
      damping += m.damping * w;
      friction += m.friction * w;
      touched = true;
    }
    bool pushes() const noexcept { return weight > 0.0 && glm::length(push) > 1e-12; }
    glm::dvec3 normal() const noexcept { return -glm::normalize(push); }
  };
  struct Hit {
    Part tip, shaft;
    double shaft_phi = 0.0, lever = 0.0;  // the shaft's touching points, and their distances up the axis
    glm::dvec3 push() const noexcept { return tip.push + shaft.push; }
    double weight() const noexcept { return tip.weight + shaft.weight; }
    double friction() const noexcept { return (tip.friction + shaft.friction) / weight(); }
  };
  static bool crease(const Hit& h) noexcept;  // the tip and the shaft on two surfaces of their own
  // With `hit`, sums the touching points' directions and tissues, each weighted by how
  // much it faces `lead` (the way the shape is pushed): the obstacle in that direction.
  // soft: the tip touches soft tissue too (false while pierced: bone alone stops it).
  bool overlaps(glm::dvec3 c, Hit* hit, double inflate_mm, glm::dvec3 lead = glm::dvec3(0.0), bool soft = true) const noexcept;
  double solidVoxel(int x, int y, int z, bool rigid_only, uint8_t* label) const noexcept;  // occupancy 0..1
  double lookVoxel(int x, int y, int z, bool rigid_only, uint8_t* label) const noexcept;  // the same, uncached
  // The voxels looked up in this update: the shell's points share most of them. A
  // direct-mapped table, forgotten by bumping the generation at each update().
  struct CachedVoxel {
    uint64_t key = ~0ull;
    uint32_t generation = 0;
    float occupancy = 0.0f;
    uint8_t label = 0;  // 0 where the voxel is not solid (its occupancy only shapes the surface)
  };
  static constexpr size_t kCacheSlots = 4096;
  mutable std::array<CachedVoxel, kCacheSlots> cache_{};
  uint32_t generation_ = 1;
  void placeShaft(glm::dvec3 axis) noexcept;

  const Llo& llo_;
  const TissueTable& tissues_;
  const MaterialField* material_ = nullptr;
  ContactField field_;
  ContactParams p_;
  ContactShape shape_;
  glm::dvec3 inv_spacing_{1.0};
  double step_mm_ = 0.25;
  std::array<glm::dvec3, kMaxShellPoints> tip_{};  // offsets from the tip's centre
  // The shaft's rings: bands along its axis [mm from the tip's centre], each a lattice of
  // rings at its pitch; a ring's points point along radial_ (odd rings turned half a step).
  struct Band {
    double from = 0.0, to = 0.0, pitch = 1.0;
  };
  static constexpr int kMaxAround = 12;
  std::array<Band, 3> bands_{};
  std::array<std::array<glm::dvec3, kMaxAround>, 2> radial_{};
  int around_ = 0;
  double shaft_top_ = 0.0;  // where the shaft ends [mm up from the tip's centre]
  int tip_n_ = 0, shaft_n_ = 0;
  glm::dvec3 axis_{0.0, 0.0, 1.0};
  glm::dvec3 proxy_{0.0};
  bool embedded_ = false;
  bool pierced_ = false;
};

}  // namespace microsim

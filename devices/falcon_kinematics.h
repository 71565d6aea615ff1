#pragma once
// Kinematics of the Novint Falcon as a delta (Clavel) parallel mechanism: three
// motor-driven upper arms 120 degrees apart, each with a parallelogram lower arm to
// the grip, so the grip translates without turning. Arm lengths default to the
// figures published by libnifalcon (a = 60 mm, b = 102.5 mm, r = 37.234 mm between the
// motor axes' and the grip joints' circles); the encoder-to-angle conversion to its
// wheel (320 slots, quadrature) and capstan (14.25 mm shaft on a 110 mm drum). The
// model leaves out the small joint offsets of the real linkage: absolute positions
// are good to a few millimetres, relative motion and force directions better; the
// config file can recalibrate every figure.
//
// Frame [mm]: origin on the motors' axis of symmetry, z out of the device towards
// the user, y up. Angles [rad]: each upper arm from its radial direction towards +z.
// All functions are noexcept, allocation-free and bounded: safe on the haptic thread.
#include <glm/glm.hpp>

#include <cstdint>

namespace microsim::falcon {

struct Geometry {
  double upper_arm_mm = 60.0;
  double lower_arm_mm = 102.5;
  double radius_offset_mm = 37.233758;  // motor-axis circle radius minus grip-joint circle radius
  double leg_angle_deg[3] = {90.0, -30.0, -150.0};
  double counts_per_revolution = 4.0 * 320.0 * (110.0 / 14.25);  // encoder counts per arm turn
  double angle_at_zero_deg = 35.0;                                // arm angle at encoder 0
  double newton_mm_per_count = 0.1;  // arm torque per motor command count [N mm]
  int max_motor_count = 4096;        // |command| limit the amplifier takes
};

// Arm angles from encoder counts, and back.
glm::dvec3 anglesFromEncoders(const Geometry& g, const int16_t enc[3]) noexcept;
// Grip position from arm angles; false where the arms cannot close (no solution).
[[nodiscard]] bool forward(const Geometry& g, const glm::dvec3& theta, glm::dvec3& position_mm) noexcept;
// Arm angles for a grip position (elbows outwards); false outside the reach.
[[nodiscard]] bool inverse(const Geometry& g, const glm::dvec3& position_mm, glm::dvec3& theta) noexcept;
// Arm torques [N mm] that make force_n [N] at the grip, at this pose (tau = J^T F by
// virtual work); false near a singular pose, where no torque is commanded.
[[nodiscard]] bool torquesForForce(const Geometry& g, const glm::dvec3& theta, const glm::dvec3& position_mm,
                                   const glm::dvec3& force_n, glm::dvec3& torque_nmm) noexcept;
// Motor commands for arm torques, saturated to max_motor_count keeping their ratio.
void motorCommands(const Geometry& g, const glm::dvec3& torque_nmm, int16_t out[3]) noexcept;

}  // namespace microsim::falcon

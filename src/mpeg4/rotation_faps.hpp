// The rotation FAPs as rotations: head pitch, yaw and roll (FAPs 48-50) and the eyeballs' yaw and pitch
// (23-26). Owns the order in which a player multiplies them (one table: the AFM player, the glTF export, the
// web player through the AFM's playback rules, and every head pose the tracker writes or the pose benchmark
// renders follow it) and the conversion between a head rotation matrix and FAPs 48-50's angles.
// Axes and signs are the FAP table's (fap_table.hpp: right-hand rule in the MPEG-4 face frame, MPEG4_FBA.md).
#pragma once

#include "mpeg4/fap_table.hpp"

#include <Eigen/Core>
#include <array>

namespace facedrive::mpeg4
{

// FAP numbers in product order, R = R(order[0]) * R(order[1]) * R(order[2]); 0 ends a shorter list.
// The head: R = R_yaw * R_pitch * R_roll; an eye: R = R_yaw * R_pitch.
inline constexpr std::array<int, 3> head_rotation_order{49, 48, 50};
inline constexpr std::array<int, 3> left_eye_rotation_order{23, 25, 0};
inline constexpr std::array<int, 3> right_eye_rotation_order{24, 26, 0};

// The rotation by angle_rad about FAP id's axis (the FAP's positive direction). Identity for FAPs
// without a direction.
[[nodiscard]] Eigen::Matrix3d fap_rotation(FapId id, double angle_rad);

// The head rotation of (pitch, yaw, roll) in radians (FAPs 48, 49, 50 times 1e-5), in the player's order.
[[nodiscard]] Eigen::Matrix3d head_rotation(const Eigen::Vector3d& pitch_yaw_roll_rad);
// Its inverse: the (pitch, yaw, roll) of a rotation matrix, pitch in [-pi/2, pi/2].
[[nodiscard]] Eigen::Vector3d head_rotation_angles(const Eigen::Matrix3d& rotation);

} // namespace facedrive::mpeg4

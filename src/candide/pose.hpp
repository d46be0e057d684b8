// Global pose and weak-perspective projection of Candide-3 (Ahlberg 2001, section 3:
// g = R S (g-bar + S sigma + A alpha) + t). The image has its origin top-left and y down; a face at
// identity rotation is seen frontally and non-mirrored, so the face's own left (+X) lands on the image's
// right and model +Y maps to image -y.
#pragma once

#include <Eigen/Core>

namespace facedrive::candide
{

struct Pose
{
    // Rotation angles in radians about the model axes, composed R = Rz(roll) * Ry(yaw) * Rx(pitch):
    // pitch about +X (positive: the face turns down), yaw about +Y (positive: it turns toward its own
    // left), roll about +Z (positive: the top tips toward -X), matching MPEG-4 FAPs 48-50.
    Eigen::Vector3d rotation_rad = Eigen::Vector3d::Zero();   // (pitch, yaw, roll)
    double scale_px = 1.0;                                    // pixels per model unit
    Eigen::Vector2d translation_px = Eigen::Vector2d::Zero(); // image position of the model origin
};

// Number of pose parameters in Jacobians: pitch, yaw, roll, scale, tx, ty (in that order).
inline constexpr int pose_param_count = 6;

[[nodiscard]] Eigen::Matrix3d rotation_matrix(const Eigen::Vector3d& rotation_rad);
// The pose's angles of a rotation matrix (the inverse of rotation_matrix; yaw in [-pi/2, pi/2]).
[[nodiscard]] Eigen::Vector3d rotation_angles(const Eigen::Matrix3d& rotation);

// d(R)/d(angle k) for k = 0 (pitch), 1 (yaw), 2 (roll).
[[nodiscard]] Eigen::Matrix3d rotation_matrix_derivative(const Eigen::Vector3d& rotation_rad, int k);

// FAPs 48-50 compose their rotation in another order: mpeg4/rotation_faps.hpp.

// Image point of model point p: u = tx + s (R p).x, v = ty - s (R p).y.
[[nodiscard]] Eigen::Vector2d project(const Pose& pose, const Eigen::Vector3d& point);

// Projects all columns (3 x N model points) to 2 x N image points.
[[nodiscard]] Eigen::Matrix2Xd project(const Pose& pose, const Eigen::Matrix3Xd& points);

} // namespace facedrive::candide

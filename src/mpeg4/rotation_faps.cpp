#include "mpeg4/rotation_faps.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace facedrive::mpeg4
{

Eigen::Matrix3d fap_rotation(FapId id, double angle_rad)
{
    const Eigen::Vector3d& axis = fap_info(id).direction;
    if (axis.isZero() || angle_rad == 0.0)
        return Eigen::Matrix3d::Identity();
    return Eigen::AngleAxisd(angle_rad, axis.normalized()).toRotationMatrix();
}

Eigen::Matrix3d head_rotation(const Eigen::Vector3d& pitch_yaw_roll_rad)
{
    Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
    for (const int fap : head_rotation_order)
    {
        if (fap != 0)
            r = r * fap_rotation(FapId{fap}, pitch_yaw_roll_rad[fap - 48]);
    }
    return r;
}

Eigen::Vector3d head_rotation_angles(const Eigen::Matrix3d& m)
{
    // Written for R = Ry(yaw) Rx(pitch) Rz(roll) about +Y, +X, +Z (the FAP table's axes for 49, 48, 50):
    // row 1 is (cos p sin r, cos p cos r, -sin p), column 2 (sin y cos p, ., cos y cos p).
    static_assert(head_rotation_order == std::array<int, 3>{49, 48, 50}, "the inverse assumes this order");
    const double pitch = std::asin(std::clamp(-m(1, 2), -1.0, 1.0));
    return {pitch, std::atan2(m(0, 2), m(2, 2)), std::atan2(m(1, 0), m(1, 1))};
}

} // namespace facedrive::mpeg4

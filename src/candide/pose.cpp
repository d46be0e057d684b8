#include "candide/pose.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace facedrive::candide
{
namespace
{

Eigen::Matrix3d rx(double a, bool derivative)
{
    const double c = std::cos(a), s = std::sin(a);
    Eigen::Matrix3d m;
    if (derivative)
    {
        m << 0, 0, 0, 0, -s, -c, 0, c, -s;
    }
    else
    {
        m << 1, 0, 0, 0, c, -s, 0, s, c;
    }
    return m;
}

Eigen::Matrix3d ry(double a, bool derivative)
{
    const double c = std::cos(a), s = std::sin(a);
    Eigen::Matrix3d m;
    if (derivative)
    {
        m << -s, 0, c, 0, 0, 0, -c, 0, -s;
    }
    else
    {
        m << c, 0, s, 0, 1, 0, -s, 0, c;
    }
    return m;
}

Eigen::Matrix3d rz(double a, bool derivative)
{
    const double c = std::cos(a), s = std::sin(a);
    Eigen::Matrix3d m;
    if (derivative)
    {
        m << -s, -c, 0, c, -s, 0, 0, 0, 0;
    }
    else
    {
        m << c, -s, 0, s, c, 0, 0, 0, 1;
    }
    return m;
}

} // namespace

Eigen::Matrix3d rotation_matrix(const Eigen::Vector3d& r)
{
    return rz(r.z(), false) * ry(r.y(), false) * rx(r.x(), false);
}

Eigen::Vector3d rotation_angles(const Eigen::Matrix3d& m)
{
    // Rz(c) Ry(b) Rx(a): row 2 is (-sin b, cos b sin a, cos b cos a), column 0 (cos c cos b, sin c cos b, .).
    const double yaw = std::asin(std::clamp(-m(2, 0), -1.0, 1.0));
    return {std::atan2(m(2, 1), m(2, 2)), yaw, std::atan2(m(1, 0), m(0, 0))};
}

Eigen::Matrix3d rotation_matrix_derivative(const Eigen::Vector3d& r, int k)
{
    return rz(r.z(), k == 2) * ry(r.y(), k == 1) * rx(r.x(), k == 0);
}

Eigen::Vector2d project(const Pose& pose, const Eigen::Vector3d& point)
{
    const Eigen::Vector3d p = rotation_matrix(pose.rotation_rad) * point;
    return {pose.translation_px.x() + pose.scale_px * p.x(), pose.translation_px.y() - pose.scale_px * p.y()};
}

Eigen::Matrix2Xd project(const Pose& pose, const Eigen::Matrix3Xd& points)
{
    const Eigen::Matrix3d r = rotation_matrix(pose.rotation_rad);
    Eigen::Matrix<double, 2, 3> p;
    p << pose.scale_px, 0, 0, 0, -pose.scale_px, 0;
    Eigen::Matrix2Xd out = (p * r) * points;
    out.colwise() += pose.translation_px;
    return out;
}

} // namespace facedrive::candide

#include "render/camera.hpp"

#include <algorithm>
#include <cmath>

namespace facedrive::render
{
namespace
{
// Rows: camera right, up, back (OpenGL camera looks down its -Z).
Eigen::Matrix3f camera_axes(const Camera& c)
{
    const Eigen::Vector3f back = (c.eye - c.target).normalized();
    const Eigen::Vector3f right = c.up.cross(back).normalized();
    const Eigen::Vector3f up = back.cross(right);
    Eigen::Matrix3f r;
    r.row(0) = right.transpose();
    r.row(1) = up.transpose();
    r.row(2) = back.transpose();
    return r;
}
} // namespace

Eigen::Matrix4f Camera::view_matrix() const
{
    const Eigen::Matrix3f r = camera_axes(*this);
    Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
    m.topLeftCorner<3, 3>() = r;
    m.topRightCorner<3, 1>() = -r * eye;
    return m;
}

Eigen::Matrix4f Camera::projection_matrix(float aspect) const
{
    const float f = 1.f / std::tan(fov_y_rad / 2.f);
    Eigen::Matrix4f p = Eigen::Matrix4f::Zero();
    p(0, 0) = f / aspect;
    p(1, 1) = f;
    p(2, 2) = (far_plane + near_plane) / (near_plane - far_plane);
    p(2, 3) = 2.f * far_plane * near_plane / (near_plane - far_plane);
    p(3, 2) = -1.f;
    return p;
}

Eigen::Vector3f Camera::project(const Eigen::Vector3f& world, int width, int height) const
{
    const Eigen::Vector3f cam = camera_axes(*this) * (world - eye);
    const float depth = -cam.z();
    const float f = 1.f / std::tan(fov_y_rad / 2.f);
    const float aspect = static_cast<float>(width) / static_cast<float>(height);
    const float x_ndc = f / aspect * cam.x() / depth;
    const float y_ndc = f * cam.y() / depth;
    return {(x_ndc + 1.f) * 0.5f * static_cast<float>(width),
            (1.f - y_ndc) * 0.5f * static_cast<float>(height), depth};
}

Eigen::ParametrizedLine<float, 3> Camera::pixel_ray(float x_px, float y_px, int width, int height) const
{
    const float t = std::tan(fov_y_rad / 2.f);
    const float aspect = static_cast<float>(width) / static_cast<float>(height);
    const float x_ndc = 2.f * x_px / static_cast<float>(width) - 1.f;
    const float y_ndc = 1.f - 2.f * y_px / static_cast<float>(height);
    const Eigen::Vector3f dir_cam(x_ndc * t * aspect, y_ndc * t, -1.f);
    return {eye, (camera_axes(*this).transpose() * dir_cam).normalized()};
}

Camera frame_box(const Eigen::AlignedBox3f& box, const Eigen::Vector3f& view_direction,
                 const Eigen::Vector3f& up, int width, int height, float fill, float fov_y_rad)
{
    Camera c;
    c.fov_y_rad = fov_y_rad;
    c.up = up.normalized();
    const Eigen::Vector3f centre = box.center();
    const Eigen::Vector3f back = view_direction.normalized();
    const Eigen::Vector3f right = c.up.cross(back).normalized();
    const Eigen::Vector3f true_up = back.cross(right);
    float half_w = 0, half_h = 0, half_d = 0;
    for (int i = 0; i < 8; ++i)
    {
        const Eigen::Vector3f d = box.corner(static_cast<Eigen::AlignedBox3f::CornerType>(i)) - centre;
        half_w = std::max(half_w, std::abs(d.dot(right)));
        half_h = std::max(half_h, std::abs(d.dot(true_up)));
        half_d = std::max(half_d, std::abs(d.dot(back)));
    }
    const float aspect = static_cast<float>(width) / static_cast<float>(height);
    const float needed = std::max(half_h, half_w / aspect) / fill;
    const float distance = needed / std::tan(fov_y_rad / 2.f) + half_d;
    c.target = centre;
    c.eye = centre + back * distance;
    c.near_plane = std::max(distance - 2.f * half_d, distance * 0.01f);
    c.far_plane = distance + 2.f * half_d;
    return c;
}

Camera frame_face(const Eigen::AlignedBox3f& face_box, int width, int height, float fill)
{
    return frame_box(face_box, Eigen::Vector3f::UnitZ(), Eigen::Vector3f::UnitY(), width, height, fill);
}

} // namespace facedrive::render

// A pinhole perspective camera (OpenGL conventions: looks down its -Z, +Y up in the image) and the helper
// that frames a head frontally. Pixel coordinates: origin top-left, x right, y down, pixel centres at .5.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace facedrive::render
{

struct Camera
{
    Eigen::Vector3f eye = Eigen::Vector3f(0, 0, 10);
    Eigen::Vector3f target = Eigen::Vector3f::Zero();
    Eigen::Vector3f up = Eigen::Vector3f::UnitY();
    float fov_y_rad = 0.35f;  // vertical field of view
    float near_plane = 0.1f;  // model units
    float far_plane = 1000.f; // model units

    [[nodiscard]] Eigen::Matrix4f view_matrix() const;                   // world -> camera
    [[nodiscard]] Eigen::Matrix4f projection_matrix(float aspect) const; // camera -> clip (GL)
    // World point -> pixel (x, y) and camera-space depth (distance along the view axis) for an image of
    // width x height; depth <= 0 means behind the camera.
    [[nodiscard]] Eigen::Vector3f project(const Eigen::Vector3f& world, int width, int height) const;
    // The ray through pixel (x, y): origin at the eye, unit direction in world space.
    [[nodiscard]] Eigen::ParametrizedLine<float, 3> pixel_ray(float x_px, float y_px, int width,
                                                              int height) const;
};

// A camera looking at `box` from direction `view_direction` (the world direction from the box centre
// toward the eye, e.g. the face frame's +Z), with `up` as the image's up, at the distance where the box
// fills `fill` of the shorter image side.
[[nodiscard]] Camera frame_box(const Eigen::AlignedBox3f& box, const Eigen::Vector3f& view_direction,
                               const Eigen::Vector3f& up, int width, int height, float fill = 0.9f,
                               float fov_y_rad = 0.35f);

// Frontal view of a face: box in face-frame coordinates (+Z gaze, +Y up), camera on +Z.
[[nodiscard]] Camera frame_face(const Eigen::AlignedBox3f& face_box, int width, int height,
                                float fill = 0.9f);

} // namespace facedrive::render

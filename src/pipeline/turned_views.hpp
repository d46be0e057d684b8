// Appearance for turned views, synthesised from a frontal training frame (issue 16). A training frame's
// Candide-3 fit (pose, shape and animation units) gives every vertex of its 2D training shape a depth, so
// the frame is a textured 3D face: turned through an out-of-plane rotation about the model origin and
// projected with the fit's own scale and position (the turns of pose_augmentation.hpp), it is rendered by
// piecewise-affine warping of each mesh triangle from the frame, a depth buffer keeping the nearest surface
// and back-facing triangles left out (Cootes et al. 2002 train view-based models on real turned views;
// here the views are made from the frontal ones). Within a visible triangle the shape-free texture is the
// frame's own; what the synthesised views add to the appearance model is what a turn does to it: the far
// cheek hidden behind the nose, the far side's triangles foreshortened (their texture resampled from fewer
// pixels) or folded away, the frame's own background showing where no triangle faces the camera.
#pragma once

#include "aam/model.hpp"
#include "candide/fit.hpp"

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <span>

namespace facedrive::pipeline
{

// A mesh shape in camera coordinates (pixels, x right, y UP, z toward the camera), origin at the fit's
// model origin in the image: 3 x N.
struct CameraShape
{
    Eigen::Matrix3Xf points;
    Eigen::Vector2f origin_px; // the image position of the model origin (the fit's translation)
};

// `shape` (2 x N image points of the training mesh) with depths `depth_px` (N, camera z in pixels, the
// fit's s (R p).z of each vertex) about `fit`'s model origin.
[[nodiscard]] CameraShape camera_shape(const Eigen::Matrix2Xf& shape, const Eigen::VectorXf& depth_px,
                                       const candide::Pose& fit);

// The camera-frame depth (pixels) of each of the fit's 113 vertices, the face `depth_scale` times as deep
// as Candide-3 (model Z scaled before the fit's rotation): s (R D p).z.
[[nodiscard]] Eigen::VectorXf candide_depth_px(const candide::FitResult& fit, double depth_scale = 1.0);

// `shape` turned by the MPEG-4 head rotation (pitch, yaw) in degrees about its origin.
[[nodiscard]] CameraShape turn(const CameraShape& shape, const Eigen::Vector2d& pitch_yaw_deg);

// 2 x N image points of a camera shape.
[[nodiscard]] Eigen::Matrix2Xf image_points(const CameraShape& shape);

// Renders `to` from `image` (grey CV_8UC1) seen as `from`: every triangle that faces the camera in both
// shapes (the sign of its y-up area as in `reference`, the model's frontal layout) is warped
// piecewise-affinely, bilinear, nearest surface first; pixels no triangle covers keep `image`'s.
[[nodiscard]] cv::Mat render_turned_view(const cv::Mat& image, const CameraShape& from, const CameraShape& to,
                                         std::span<const aam::Triangle> triangles,
                                         const Eigen::Matrix2Xf& reference);

} // namespace facedrive::pipeline

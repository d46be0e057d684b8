// Which Candide-3 triangles face the camera: in a frontal view the side (cheek/temple) and inner (lip,
// eyelid-fold) triangles fold over or collapse in projection, which breaks a piecewise-affine 2D warp.
#pragma once

#include "candide/model.hpp"
#include "candide/pose.hpp"

#include <vector>

namespace facedrive::candide
{

// The model's triangles wound consistently, counter-clockwise seen from +Z for the face (candide3.wfm's
// own winding is mixed), same order as model.triangles.
[[nodiscard]] std::vector<std::array<int, 3>> consistently_oriented_triangles(const Model& model);

// Indices into model.triangles of triangles whose (consistently oriented) normal points toward the viewer
// (+Z) by more than `min_cos` in the neutral frontal view and whose projected area is at least
// `min_area_fraction` of the mean projected triangle area (so slivers and folded triangles are left out).
[[nodiscard]] std::vector<int> frontal_triangles(const Model& model, double min_cos = 0.2,
                                                 double min_area_fraction = 0.05);

// The same test for a posed 3D shape (3 x N model frame, rotated by pose): facing the camera after R.
[[nodiscard]] std::vector<int> visible_triangles(const Model& model, const Eigen::Matrix3Xf& shape_3d,
                                                 const Pose& pose, double min_cos = 0.2);

} // namespace facedrive::candide

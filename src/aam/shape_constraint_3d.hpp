// The 2D+3D constraint of Xiao, Baker, Matthews & Kanade ("Real-time combined 2D+3D Active Appearance
// Models", CVPR 2004) for the POIC fitter, in alternating form: after each POIC update the 2D shape is
// fitted by the Candide-3 face (rotation, scale, translation, shape and animation units, a MAP fit:
// candide/fit.hpp) and moved part of the way toward that face's projection, before it is projected back
// onto the 2D model. The paper adds K ||s - P(3D)||^2 to the Gauss-Newton cost and solves both together;
// here the two least-squares problems take turns each iteration (one block-coordinate step of the same
// cost with K = weight / (1 - weight)), which keeps the POIC update matrix unchanged. Off by default: on
// the pose benchmark it changed no figure (docs/pose-benchmark.md). apply() runs the Candide fit in the
// fitter's workspace (candide::LandmarkFitter::fit_points) and allocates nothing
// (tests/aam/shape_constraint_3d_test.cpp counts).
#pragma once

#include "candide/fit.hpp"
#include "candide/model.hpp"

#include <Eigen/Core>

namespace facedrive::aam
{

struct Shape3dConstraintOptions
{
    float weight = 0.5f; // fraction of the way toward the 3D face's projection per iteration (0: off)
    candide::FitOptions fit = default_fit();

    [[nodiscard]] static candide::FitOptions default_fit()
    {
        candide::FitOptions o;
        o.max_iterations = 8;
        return o;
    }
};

class Shape3dConstraint
{
public:
    // `model` is the mesh the AAM's vertices are (Candide-3: the AAM has all its vertices). Throws Error
    // when the vertex count differs from `aam_vertices`.
    Shape3dConstraint(const candide::Model& model, int aam_vertices, Shape3dConstraintOptions options = {});
    ~Shape3dConstraint();
    Shape3dConstraint(Shape3dConstraint&&) noexcept;
    Shape3dConstraint& operator=(Shape3dConstraint&&) noexcept;

    // Pulls `shape` (2 x N, any pixel frame that is a similarity of the image's) toward the projection of
    // the 3D face fitted to it; last_pose() is that face's pose (in the frame of `shape`). Allocates nothing.
    void apply(Eigen::Matrix2Xf& shape);
    // Fits the 3D face to a final shape (image pixels) without changing it: the pose and the units of that
    // frame (allocates the result).
    [[nodiscard]] const candide::FitResult& fit(const Eigen::Matrix2Xf& shape);
    [[nodiscard]] const candide::FitResult& last_fit() const noexcept { return last_; }
    // The pose of the last apply() or fit().
    [[nodiscard]] const candide::Pose& last_pose() const noexcept { return pose_; }
    [[nodiscard]] const Shape3dConstraintOptions& options() const noexcept { return options_; }

private:
    candide::LandmarkFitter fitter_;
    Shape3dConstraintOptions options_;
    candide::FitResult last_;
    candide::Pose pose_;
};

} // namespace facedrive::aam

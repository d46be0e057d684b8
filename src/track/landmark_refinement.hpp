// `track --refine` (issue 15): the model's landmark refinement (aam::LandmarkRefinement) applied after each
// frame's fit. The fitted Candide-3 shape is extended to the model's mesh (its added vertices on their
// edges), the refinement's landmarks read off it and moved by the regressor, and the moves spread over the
// mesh by the correction solve of the training shapes (candide::correction_map), precomputed once for the
// refinement's fixed landmark set: per frame, one (N x L) x (L x 2) product. A result that would fold a
// warped triangle is halved, then quartered; if that still folds, it is not used (the fit stays as it was).
// The refined shape is an output only: the next frame's fit still starts from the AAM's own fit.
#pragma once

#include "aam/model.hpp"

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace facedrive::track
{

class LandmarkRefiner
{
public:
    // Keeps a reference to `model` (it must outlive the refiner). Throws Error naming `model_name` when the
    // model holds no refinement (trained without it, or a version 2 file).
    LandmarkRefiner(const aam::AamModel& model, const std::string& model_name);

    // Refines `shape` (2 x Candide-3's vertices, or all the model's) in place for the frame `gray_f32`
    // (CV_32F). Returns false, leaving `shape` as it was, when even a quarter of the move would fold a
    // triangle.
    // Allocates nothing once it has run once for a shape of this size.
    bool refine(const cv::Mat& gray_f32, Eigen::Matrix2Xf& shape);

    [[nodiscard]] std::size_t refined_frames() const noexcept { return refined_; }
    [[nodiscard]] std::size_t rejected_frames() const noexcept { return rejected_; }
    // Refined frames that took half or a quarter of the move (the whole would have folded).
    [[nodiscard]] std::size_t partial_frames() const noexcept { return partial_; }

private:
    const aam::AamModel& model_;
    aam::LandmarkRegressor regressor_; // a copy: refine() keeps its workspace
    Eigen::MatrixXf map_;              // N x L: vertex displacements per landmark residual
    Eigen::Matrix2Xf extended_, corrected_, marks_;
    Eigen::MatrixX2f residuals_, displacement_;
    std::size_t refined_ = 0, rejected_ = 0, partial_ = 0;
};

} // namespace facedrive::track

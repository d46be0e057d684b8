// `track --refine` (issue 15): the model's landmark refinement (aam::LandmarkRefinement) applied after each
// frame's fit. The refinement's landmarks are read off the fitted Candide-3 shape (a landmark on an added
// vertex is the point on its edge), moved by the regressor, and the moves spread over Candide-3's vertices by
// the correction solve of the training shapes on Candide-3's own mesh (candide::correction_map: landmarks
// between vertices are met in the least-squares sense), precomputed once for the refinement's fixed
// landmark set: per frame, one (113 x L) x (L x 2) product. A move that would fold a warped triangle of the
// model's mesh is halved, then quartered; if that still folds, it is not used (the fit stays as it was).
// The refined shape is an output only: the next frame's fit still starts from the AAM's own fit.
#pragma once

#include "aam/model.hpp"

#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>
#include <span>
#include <string>
#include <vector>

namespace facedrive::track
{

class LandmarkRefiner
{
public:
    // Keeps a reference to `model` (it must outlive the refiner); `source_triangles` are the source mesh's
    // (Candide-3's) triangles. Throws Error naming `model_name` when the model holds no refinement (trained
    // without it, or a version 2 file).
    LandmarkRefiner(const aam::AamModel& model, std::span<const std::array<int, 3>> source_triangles,
                    const std::string& model_name);

    // Refines `shape` (2 x the source mesh's vertices, as the tracker hands them on) in place for `gray_f32`
    // (CV_32F). Returns false, leaving `shape` as it was, when even a quarter of the move would fold a
    // triangle.
    // Allocates nothing once it has run once for a shape of this size.
    bool refine(const cv::Mat& gray_f32, Eigen::Matrix2Xf& shape);

    // Runs only the first `count` stages of the cascade (all when count <= 0 or more than it has): each
    // costs about the same, the first ones gain the most (docs/landmark-accuracy.md).
    void set_stage_count(int count) noexcept { stage_count_ = count > 0 ? count : -1; }

    [[nodiscard]] std::size_t refined_frames() const noexcept { return refined_; }
    [[nodiscard]] std::size_t rejected_frames() const noexcept { return rejected_; }
    // Refined frames that took half or a quarter of the move (the whole would have folded).
    [[nodiscard]] std::size_t partial_frames() const noexcept { return partial_; }

private:
    const aam::AamModel& model_;
    std::vector<candide::SurfacePoint> points_; // the refinement's landmarks on the source mesh
    aam::LandmarkRegressor regressor_;          // a copy: refine() keeps its workspace
    Eigen::MatrixXf map_;                       // B x L: source vertex displacements per landmark residual
    Eigen::Matrix2Xf extended_, extended_corrected_, corrected_, marks_;
    Eigen::MatrixX2f residuals_, displacement_;
    std::size_t refined_ = 0, rejected_ = 0, partial_ = 0;
    int stage_count_ = -1;
};

} // namespace facedrive::track

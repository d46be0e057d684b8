// The tracker's fitter: the AAM Project-Out Inverse Compositional fitter (aam/poic_fitter.hpp) behind the
// small interface the tracking state machine drives (ShapeFitter in tracker.hpp), with more iterations
// when starting from a detection box than when starting from the previous frame.
#pragma once

#include "aam/poic_fitter.hpp"
#include "aam/shape_constraint_3d.hpp"
#include "candide/model.hpp"
#include "track/tracker.hpp"

#include <memory>
#include <optional>
#include <string_view>

namespace facedrive::track
{

struct AamFitterOptions
{
    aam::FitOptions from_shape;                 // tracking: start at the previous frame's fit
    aam::FitOptions from_box = detection_fit(); // after a detection: a rougher start
    // Starts tried after a detection (1: the box's own start; up to 9: also the box shifted by 6% of its
    // width left, right, up, down and scaled by 0.93 and 1.07, then the diagonals); the fit with the best
    // quality score is kept.
    int detection_starts = 1;
    // The 2D+3D constraint with Candide-3 (aam/shape_constraint_3d.hpp); nullopt: the plain 2D fit.
    std::optional<aam::Shape3dConstraintOptions> constraint_3d;

    [[nodiscard]] static aam::FitOptions detection_fit()
    {
        aam::FitOptions o;
        o.max_iterations = {20, 10};
        return o;
    }

    // The same algorithm for both kinds of start: "poic" (default), "sic" (simultaneous, project-out
    // form) or "sic-huber" (with Huber weighting). Throws Error for another name.
    void set_algorithm(std::string_view name);
};

class AamShapeFitter
{
public:
    // Keeps a reference: `model` must outlive the fitter. One per thread.
    explicit AamShapeFitter(const aam::AamModel& model, AamFitterOptions options = {})
        : fitter_(model), options_(std::move(options))
    {
        if (options_.constraint_3d)
        {
            candide_ = std::make_unique<candide::Model>(candide::load_default_model());
            constraint_ = std::make_unique<aam::Shape3dConstraint>(*candide_, model.vertex_count(),
                                                                   *options_.constraint_3d);
            fitter_.set_shape_constraint(constraint_.get());
        }
    }

    // Into `out`, reusing its shape buffer: tracking from a shape allocates nothing once sized.
    void fit_from_shape(const cv::Mat& gray_f32, const Eigen::Matrix2Xf& start, FitOutcome& out)
    {
        fitter_.fit(gray_f32, start, options_.from_shape, result_);
        outcome(result_, out);
    }
    void fit_from_box(const cv::Mat& gray_f32, const cv::Rect& box, FitOutcome& out);
    // The same, returning a new outcome.
    [[nodiscard]] FitOutcome fit_from_shape(const cv::Mat& gray_f32, const Eigen::Matrix2Xf& start)
    {
        FitOutcome out;
        fit_from_shape(gray_f32, start, out);
        return out;
    }
    [[nodiscard]] FitOutcome fit_from_box(const cv::Mat& gray_f32, const cv::Rect& box)
    {
        FitOutcome out;
        fit_from_box(gray_f32, box, out);
        return out;
    }

    [[nodiscard]] aam::PoicFitter& fitter() noexcept { return fitter_; }
    // The quality details of the last fit (residual, shape parameter bound).
    [[nodiscard]] const aam::FitQuality& last_quality() const noexcept { return last_quality_; }

private:
    void outcome(const aam::FitResult& r, FitOutcome& out)
    {
        last_quality_ = r.quality;
        out.converged = r.status != aam::FitStatus::Diverged;
        out.quality = r.quality.score;
        out.shape = r.shape;
        out.iterations = r.iterations;
    }

    std::unique_ptr<candide::Model> candide_;
    std::unique_ptr<aam::Shape3dConstraint> constraint_;
    aam::PoicFitter fitter_;
    AamFitterOptions options_;
    aam::FitQuality last_quality_;
    aam::FitResult result_, attempt_; // reused: the fit's output, and a detection start's candidate
};

static_assert(ShapeFitter<AamShapeFitter>);

} // namespace facedrive::track

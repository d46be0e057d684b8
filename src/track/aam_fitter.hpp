// The tracker's fitter: the AAM Project-Out Inverse Compositional fitter (aam/poic_fitter.hpp) behind the
// small interface the tracking state machine drives (ShapeFitter in tracker.hpp), with more iterations
// when starting from a detection box than when starting from the previous frame. A model on a refined mesh
// (Candide-3 plus vertices added on its edges, aam/model.hpp) is fitted on all its vertices, but the
// outcomes carry Candide-3's vertices only, as every consumer of a tracked shape expects; a start given
// with those alone is completed through the shape model (aam/shape_completion.hpp).
#pragma once

#include "aam/poic_fitter.hpp"
#include "aam/shape_completion.hpp"
#include "aam/shape_constraint_3d.hpp"
#include "candide/face_depth.hpp"
#include "candide/model.hpp"
#include "candide/refined_mesh.hpp"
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
        : fitter_(model), options_(std::move(options)),
          completion_(model.levels.front().shape,
                      model.source_vertex_count > 0
                          ? std::min(model.source_vertex_count, model.vertex_count())
                          : model.vertex_count()),
          outcome_vertices_(completion_.given())
    {
        if (options_.constraint_3d)
        {
            // The 3D face is as deep as people's (data/candide/face_depth.json), as the turned views were.
            candide_ = std::make_unique<candide::Model>(candide::extend_model(
                candide::deepened(candide::load_default_model(), candide::load_face_depth_scale()),
                model.added_vertices));
            constraint_ = std::make_unique<aam::Shape3dConstraint>(*candide_, model.vertex_count(),
                                                                   *options_.constraint_3d);
            fitter_.set_shape_constraint(constraint_.get());
        }
    }

    // Into `out`, reusing its shape buffer: tracking from a shape allocates nothing once sized. `start` has
    // all the model's vertices or only Candide-3's.
    void fit_from_shape(const cv::Mat& gray_f32, const Eigen::Matrix2Xf& start, FitOutcome& out)
    {
        if (start.cols() == completion_.given() && start.cols() != fitter_.model().vertex_count())
        {
            completion_.complete(start, full_start_);
            fitter_.fit(gray_f32, full_start_, options_.from_shape, result_);
        }
        else
        {
            fitter_.fit(gray_f32, start, options_.from_shape, result_);
        }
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
    // The last fit on all the model's vertices (the outcome's shape is its first Candide-3 columns).
    [[nodiscard]] const Eigen::Matrix2Xf& full_shape() const noexcept { return result_.shape; }
    // The quality details of the last fit (residual, shape parameter bound).
    [[nodiscard]] const aam::FitQuality& last_quality() const noexcept { return last_quality_; }

private:
    void outcome(const aam::FitResult& r, FitOutcome& out)
    {
        last_quality_ = r.quality;
        out.converged = r.status != aam::FitStatus::Diverged;
        out.quality = r.quality.score;
        out.shape = r.shape.leftCols(outcome_vertices_);
        out.iterations = r.iterations;
    }

    std::unique_ptr<candide::Model> candide_;
    std::unique_ptr<aam::Shape3dConstraint> constraint_;
    aam::PoicFitter fitter_;
    AamFitterOptions options_;
    aam::FitQuality last_quality_;
    aam::FitResult result_, attempt_; // reused: the fit's output, and a detection start's candidate
    aam::ShapeCompletion completion_;
    int outcome_vertices_ = 0;    // Candide-3's: the leading vertices an outcome carries
    Eigen::Matrix2Xf full_start_; // a Candide-3 start completed to all vertices
};

static_assert(ShapeFitter<AamShapeFitter>);

} // namespace facedrive::track

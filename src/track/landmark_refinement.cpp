#include "track/landmark_refinement.hpp"

#include "candide/landmark_correction.hpp"
#include "core/error.hpp"

#include <limits>

namespace facedrive::track
{

LandmarkRefiner::LandmarkRefiner(const aam::AamModel& model, const std::string& model_name) : model_(model)
{
    if (!model.refinement || model.refinement->regressor.empty())
    {
        throw Error(model_name +
                    ": the model has no landmark refinement (--refine needs a model trained with "
                    "`facedrive train --images DIR --scheme ...` by this version, without --no-refinement)");
    }
    const aam::LandmarkRefinement& r = *model.refinement;
    regressor_ = r.regressor;
    map_ = candide::correction_map(model.levels.front().shape.mean, r.mesh, r.points);
    const auto n = static_cast<Eigen::Index>(model.vertex_count());
    const auto l = static_cast<Eigen::Index>(r.points.size());
    extended_.resize(2, n);
    corrected_.resize(2, n);
    marks_.setConstant(2, r.landmark_count, std::numeric_limits<float>::quiet_NaN());
    residuals_.resize(l, 2);
    displacement_.resize(n, 2);
}

bool LandmarkRefiner::refine(const cv::Mat& gray_f32, Eigen::Matrix2Xf& shape)
{
    const int base = model_.source_vertex_count > 0 ? model_.source_vertex_count : model_.vertex_count();
    const Eigen::Index given = shape.cols();
    const aam::LandmarkRefinement& r = *model_.refinement;
    // The added vertices on their edges (as candide::extend_shape, without allocating).
    extended_.leftCols(given) = shape;
    if (given < model_.vertex_count())
    {
        for (std::size_t i = 0; i < model_.added_vertices.size(); ++i)
        {
            const candide::EdgeVertex& e = model_.added_vertices[i];
            extended_.col(base + static_cast<Eigen::Index>(i)) =
                (1 - e.t) * extended_.col(e.a) + e.t * extended_.col(e.b);
        }
    }
    const std::vector<int>& columns = regressor_.columns();
    for (std::size_t i = 0; i < columns.size(); ++i)
    {
        marks_.col(columns[i]) = r.points[i].on(extended_);
    }
    regressor_.refine(gray_f32, marks_);
    for (std::size_t i = 0; i < columns.size(); ++i)
    {
        residuals_.row(static_cast<Eigen::Index>(i)) =
            (marks_.col(columns[i]) - r.points[i].on(extended_)).transpose();
    }
    displacement_.noalias() = map_ * residuals_;
    // Where the whole move would fold a warped triangle, half of it, then a quarter; else none.
    float step = 1.0f;
    for (int attempt = 0; attempt < 3; ++attempt, step *= 0.5f)
    {
        corrected_ = extended_ + step * displacement_.transpose();
        if (candide::count_flipped_triangles(extended_, corrected_, model_.levels.front().shape.triangles) ==
            0)
        {
            shape = corrected_.leftCols(given);
            ++refined_;
            partial_ += attempt > 0 ? 1 : 0;
            return true;
        }
    }
    ++rejected_;
    return false;
}

} // namespace facedrive::track

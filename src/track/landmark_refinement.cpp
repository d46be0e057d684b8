#include "track/landmark_refinement.hpp"

#include "candide/landmark_correction.hpp"
#include "candide/refined_mesh.hpp"
#include "core/error.hpp"

#include <limits>

namespace facedrive::track
{
namespace
{

// A landmark on the model's mesh as a point of the source mesh: an added vertex is a point on its edge.
candide::SurfacePoint on_source_mesh(const candide::SurfacePoint& point, const aam::AamModel& model)
{
    candide::SurfacePoint out;
    out.count = 0;
    out.weights.fill(0.0f);
    const auto add = [&out](int vertex, float weight)
    {
        for (int k = 0; k < out.count; ++k)
        {
            if (out.vertices[static_cast<std::size_t>(k)] == vertex)
            {
                out.weights[static_cast<std::size_t>(k)] += weight;
                return;
            }
        }
        if (out.count == candide::SurfacePoint::max_vertices)
        {
            throw Error("landmark refinement: a landmark spans more than " +
                        std::to_string(candide::SurfacePoint::max_vertices) + " source vertices");
        }
        out.vertices[static_cast<std::size_t>(out.count)] = vertex;
        out.weights[static_cast<std::size_t>(out.count)] = weight;
        ++out.count;
    };
    for (int k = 0; k < point.count; ++k)
    {
        const int v = point.vertices[static_cast<std::size_t>(k)];
        const float w = point.weights[static_cast<std::size_t>(k)];
        if (v < model.source_vertex_count)
        {
            add(v, w);
            continue;
        }
        const candide::EdgeVertex& e =
            model.added_vertices[static_cast<std::size_t>(v - model.source_vertex_count)];
        add(e.a, w * (1 - e.t));
        add(e.b, w * e.t);
    }
    for (int k = out.count; k < candide::SurfacePoint::max_vertices; ++k)
    {
        out.vertices[static_cast<std::size_t>(k)] = out.vertices[0];
    }
    return out;
}

} // namespace

LandmarkRefiner::LandmarkRefiner(const aam::AamModel& model,
                                 std::span<const std::array<int, 3>> source_triangles,
                                 const std::string& model_name)
    : model_(model)
{
    if (!model.refinement || model.refinement->regressor.empty())
    {
        throw Error(model_name +
                    ": the model has no landmark refinement (--refine needs a model trained with "
                    "`facedrive train --images DIR --scheme ...` by this version, without --no-refinement)");
    }
    const aam::LandmarkRefinement& r = *model.refinement;
    regressor_ = r.regressor;
    const int base = model.source_vertex_count > 0 ? model.source_vertex_count : model.vertex_count();
    for (const candide::SurfacePoint& p : r.points)
    {
        points_.push_back(on_source_mesh(p, model));
    }
    map_ = candide::correction_map(model.levels.front().shape.mean.leftCols(base), source_triangles, points_);
    const auto n = static_cast<Eigen::Index>(model.vertex_count());
    const auto l = static_cast<Eigen::Index>(r.points.size());
    extended_.resize(2, n);
    extended_corrected_.resize(2, n);
    corrected_.resize(2, base);
    marks_.setConstant(2, r.landmark_count, std::numeric_limits<float>::quiet_NaN());
    residuals_.resize(l, 2);
    displacement_.resize(base, 2);
}

bool LandmarkRefiner::refine(const cv::Mat& gray_f32, Eigen::Matrix2Xf& shape)
{
    if (shape.cols() != corrected_.cols())
    {
        throw Error("landmark refinement: a shape of " + std::to_string(shape.cols()) +
                    " vertices, expected " + std::to_string(corrected_.cols()));
    }
    const std::vector<int>& columns = regressor_.columns();
    for (std::size_t i = 0; i < columns.size(); ++i)
    {
        marks_.col(columns[i]) = points_[i].on(shape);
    }
    regressor_.refine(gray_f32, marks_, stage_count_);
    for (std::size_t i = 0; i < columns.size(); ++i)
    {
        residuals_.row(static_cast<Eigen::Index>(i)) =
            (marks_.col(columns[i]) - points_[i].on(shape)).transpose();
    }
    displacement_.noalias() = map_ * residuals_;
    // The warped triangles of the model's mesh (added vertices on their edges) must keep their orientation:
    // where the whole move would fold one, half of it, then a quarter; else none.
    const int base = static_cast<int>(shape.cols());
    candide::extend_shape_into(shape, base, model_.added_vertices, extended_);
    float step = 1.0f;
    for (int attempt = 0; attempt < 3; ++attempt, step *= 0.5f)
    {
        corrected_ = shape + step * displacement_.transpose();
        candide::extend_shape_into(corrected_, base, model_.added_vertices, extended_corrected_);
        if (candide::count_flipped_triangles(extended_, extended_corrected_,
                                             model_.levels.front().shape.triangles) == 0)
        {
            shape = corrected_;
            ++refined_;
            partial_ += attempt > 0 ? 1 : 0;
            return true;
        }
    }
    ++rejected_;
    return false;
}

} // namespace facedrive::track

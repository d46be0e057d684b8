#include "track/landmark_accuracy.hpp"

#include "core/error.hpp"

#include <cmath>
#include <limits>

namespace facedrive::track
{

LandmarkError landmark_error(const Eigen::Matrix2Xf& predicted, const Eigen::Matrix2Xf& annotated,
                             const candide::LandmarkScheme& scheme)
{
    if (predicted.cols() != scheme.landmark_count || annotated.cols() != scheme.landmark_count)
    {
        throw Error("landmark error: " + std::to_string(predicted.cols()) + " predicted and " +
                    std::to_string(annotated.cols()) + " annotated points, scheme '" + scheme.name +
                    "' has " + std::to_string(scheme.landmark_count));
    }
    if (scheme.normaliser[0] < 0)
    {
        throw Error("landmark error: scheme '" + scheme.name + "' names no normalising landmark pair");
    }
    LandmarkError out;
    out.reference_px = (annotated.col(scheme.normaliser[0]) - annotated.col(scheme.normaliser[1])).norm();
    if (!(out.reference_px > 0))
    {
        throw Error("landmark error: the markup's normalising points coincide or are missing");
    }
    std::vector<double> distance(static_cast<std::size_t>(scheme.landmark_count),
                                 std::numeric_limits<double>::quiet_NaN());
    double sum = 0;
    for (int l = 0; l < scheme.landmark_count; ++l)
    {
        if (predicted.col(l).allFinite() && annotated.col(l).allFinite())
        {
            distance[static_cast<std::size_t>(l)] =
                (predicted.col(l) - annotated.col(l)).norm() / out.reference_px;
            sum += distance[static_cast<std::size_t>(l)];
            ++out.points;
        }
    }
    out.mean = out.points > 0 ? sum / out.points : std::numeric_limits<double>::quiet_NaN();
    for (const auto& group : scheme.groups)
    {
        double group_sum = 0;
        int count = 0;
        for (int l = group.first; l <= group.last; ++l)
        {
            const double d = distance[static_cast<std::size_t>(l)];
            if (std::isfinite(d))
            {
                group_sum += d;
                ++count;
            }
        }
        out.per_group.push_back(count > 0 ? group_sum / count : std::numeric_limits<double>::quiet_NaN());
        out.group_points.push_back(count);
    }
    return out;
}

void LandmarkErrorSummary::add(const LandmarkError& e)
{
    per_group.resize(e.per_group.size(), 0.0);
    for (std::size_t g = 0; g < e.per_group.size(); ++g)
    {
        per_group[g] += e.per_group[g];
    }
    mean += e.mean;
    ++images;
}

LandmarkErrorSummary LandmarkErrorSummary::averaged() const
{
    LandmarkErrorSummary out = *this;
    const double n = images > 0 ? images : 1;
    out.mean /= n;
    for (double& g : out.per_group)
    {
        g /= n;
    }
    return out;
}

} // namespace facedrive::track

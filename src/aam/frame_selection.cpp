#include "aam/frame_selection.hpp"

#include "aam/shape_model.hpp"
#include "core/error.hpp"

#include <algorithm>
#include <limits>

namespace facedrive::aam
{

std::vector<int> select_varied_shapes(const std::vector<Eigen::Matrix2Xf>& shapes, int count,
                                      const FrameSelectionOptions& options)
{
    if (shapes.empty() || count <= 0)
    {
        return {};
    }
    for (const auto& s : shapes)
    {
        if (s.cols() != shapes.front().cols())
        {
            throw Error("frame selection: shapes have different point counts");
        }
    }
    if (shapes.size() == 1)
    {
        return {0};
    }
    Eigen::Matrix2Xf mean;
    const std::vector<Eigen::Matrix2Xf> aligned = procrustes_align(shapes, mean);
    const std::size_t n = aligned.size();
    std::vector<float> to_mean(n);
    for (std::size_t i = 0; i < n; ++i)
    {
        to_mean[i] = (aligned[i] - mean).norm();
    }
    std::vector<float> sorted = to_mean;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(n / 2), sorted.end());
    const float limit = std::max(options.outlier_factor * sorted[n / 2], options.min_outlier_distance);
    std::vector<int> usable;
    for (std::size_t i = 0; i < n; ++i)
    {
        if (to_mean[i] <= limit)
        {
            usable.push_back(static_cast<int>(i));
        }
    }
    std::vector<int> chosen;
    if (usable.empty())
    {
        return chosen;
    }
    // Start from the most typical shape, then repeatedly add the one farthest from all chosen.
    int first = usable.front();
    for (int i : usable)
    {
        if (to_mean[static_cast<std::size_t>(i)] < to_mean[static_cast<std::size_t>(first)])
        {
            first = i;
        }
    }
    std::vector<float> distance(n, std::numeric_limits<float>::max());
    int next = first;
    while (static_cast<int>(chosen.size()) < count && next >= 0)
    {
        chosen.push_back(next);
        distance[static_cast<std::size_t>(next)] = -1;
        int best = -1;
        float best_distance = -1;
        for (int i : usable)
        {
            auto& d = distance[static_cast<std::size_t>(i)];
            if (d < 0)
            {
                continue;
            }
            d = std::min(
                d, (aligned[static_cast<std::size_t>(i)] - aligned[static_cast<std::size_t>(next)]).norm());
            if (d > best_distance)
            {
                best_distance = d;
                best = i;
            }
        }
        next = best;
    }
    std::sort(chosen.begin(), chosen.end());
    return chosen;
}

} // namespace facedrive::aam

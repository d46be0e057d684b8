#include "track/tracker.hpp"

#include <cmath>

namespace facedrive::track
{

std::string_view to_string(FrameStatus status)
{
    switch (status)
    {
    case FrameStatus::Tracked:
        return "tracked";
    case FrameStatus::Redetected:
        return "redetected";
    case FrameStatus::Lost:
        break;
    }
    return "lost";
}

cv::Rect shape_bounds(const Eigen::Matrix2Xf& shape)
{
    if (shape.cols() == 0)
    {
        return {};
    }
    const Eigen::Vector2f lo = shape.rowwise().minCoeff();
    const Eigen::Vector2f hi = shape.rowwise().maxCoeff();
    const int x0 = static_cast<int>(std::floor(lo.x()));
    const int y0 = static_cast<int>(std::floor(lo.y()));
    return {x0, y0, static_cast<int>(std::ceil(hi.x())) - x0, static_cast<int>(std::ceil(hi.y())) - y0};
}

bool plausible_shape(const Eigen::Matrix2Xf& shape, const cv::Size& image, const TrackerOptions& options)
{
    if (shape.cols() == 0 || !shape.allFinite())
    {
        return false;
    }
    const Eigen::Vector2f lo = shape.rowwise().minCoeff();
    const Eigen::Vector2f hi = shape.rowwise().maxCoeff();
    const float width = hi.x() - lo.x();
    const Eigen::Vector2f centre = 0.5f * (lo + hi);
    return width >= options.min_face_px && width <= options.max_face_ratio * image.width && centre.x() >= 0 &&
           centre.y() >= 0 && centre.x() < image.width && centre.y() < image.height;
}

} // namespace facedrive::track

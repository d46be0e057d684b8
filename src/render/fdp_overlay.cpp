#include "render/fdp_overlay.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>

namespace facedrive::render
{
namespace
{
cv::Scalar group_color(const std::string& name)
{
    static const cv::Scalar colors[] = {
        {255, 255, 255}, {255, 255, 255}, {60, 220, 60},   // 2: green
        {255, 200, 40},  {40, 200, 255},  {200, 120, 255}, // 3: blue-ish, 4: orange, 5: pink
        {0, 0, 255},     {255, 255, 255}, {60, 60, 255},   // 6, 7, 8: red
        {0, 255, 255},   {255, 0, 255},   {180, 180, 180}, // 9: yellow, 10: magenta, 11: grey
    };
    const int group = std::atoi(name.c_str());
    return group >= 0 && group < 12 ? colors[group] : cv::Scalar(255, 255, 255);
}
} // namespace

void draw_fdps(cv::Mat& image, const Camera& camera, const mpeg4::FdpPositions& points,
               const FdpOverlayOptions& options)
{
    for (const auto& [name, position] : points)
    {
        const Eigen::Vector3f p = camera.project(position.cast<float>(), image.cols, image.rows);
        if (p.z() <= 0.f)
        {
            continue;
        }
        const cv::Point centre(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y())));
        if (centre.x < 0 || centre.y < 0 || centre.x >= image.cols || centre.y >= image.rows)
        {
            continue;
        }
        bool hidden = false;
        if (options.depth != nullptr && options.depth->size() == image.size())
        {
            const float surface = options.depth->at<float>(centre);
            hidden =
                std::isfinite(surface) && p.z() > surface + 0.02f * (camera.far_plane - camera.near_plane);
        }
        const cv::Scalar color = group_color(name);
        cv::circle(image, centre, options.radius_px + 1, cv::Scalar(0, 0, 0), hidden ? 1 : cv::FILLED,
                   cv::LINE_AA);
        cv::circle(image, centre, options.radius_px, color, hidden ? 1 : cv::FILLED, cv::LINE_AA);
        if (options.labels)
        {
            const cv::Point at = centre + cv::Point(options.radius_px + 2, -options.radius_px - 1);
            cv::putText(image, name, at, cv::FONT_HERSHEY_SIMPLEX, options.font_scale, cv::Scalar(0, 0, 0), 2,
                        cv::LINE_AA);
            cv::putText(image, name, at, cv::FONT_HERSHEY_SIMPLEX, options.font_scale, color, 1, cv::LINE_AA);
        }
    }
}

} // namespace facedrive::render

// Colour-mapped per-vertex values on a shaded render.
#include "render/heat_overlay.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>

namespace facedrive::render
{

cv::Mat heat_overlay(const RenderBuffers& shaded, const head::Mesh& mesh, const Eigen::VectorXf& value,
                     float full_scale)
{
    if (full_scale <= 0)
    {
        full_scale = value.size() > 0 ? value.maxCoeff() : 0.0f;
    }
    const float scale = full_scale > 0 ? 255.0f / full_scale : 0.0f;
    cv::Mat level(shaded.triangle_id.size(), CV_8UC1, cv::Scalar(0));
    for (int y = 0; y < level.rows; ++y)
    {
        for (int x = 0; x < level.cols; ++x)
        {
            const int t = shaded.triangle_id.at<int>(y, x);
            if (t >= 0)
            {
                const auto tri = mesh.triangles.col(t);
                const float m = (value[tri[0]] + value[tri[1]] + value[tri[2]]) / 3.0f;
                level.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(std::clamp(m * scale, 0.0f, 255.0f));
            }
        }
    }
    cv::Mat colour;
    cv::applyColorMap(level, colour, cv::COLORMAP_JET);
    cv::Mat out = shaded.color.clone();
    for (int y = 0; y < out.rows; ++y)
    {
        for (int x = 0; x < out.cols; ++x)
        {
            if (shaded.triangle_id.at<int>(y, x) >= 0)
            {
                const auto& g = shaded.color.at<cv::Vec3b>(y, x);
                const float light = 0.35f + 0.65f * static_cast<float>(g[1]) / 255.0f;
                const auto& c = colour.at<cv::Vec3b>(y, x);
                out.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<std::uint8_t>(c[0] * light),
                                                    cv::saturate_cast<std::uint8_t>(c[1] * light),
                                                    cv::saturate_cast<std::uint8_t>(c[2] * light));
            }
        }
    }
    return out;
}

} // namespace facedrive::render

#include "candide/overlay.hpp"

#include "candide/visibility.hpp"

#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

namespace facedrive::candide
{
namespace
{

cv::Point2f to_cv(const Eigen::Vector2f& p)
{
    return {p.x(), p.y()};
}

// Sub-pixel line drawing (4 fractional bits) so small faces still look right.
void line(cv::Mat& image, const Eigen::Vector2f& a, const Eigen::Vector2f& b, const cv::Scalar& colour,
          int thickness)
{
    constexpr int shift = 4;
    constexpr float k = 1 << shift;
    cv::line(image, cv::Point(cvRound(a.x() * k), cvRound(a.y() * k)),
             cv::Point(cvRound(b.x() * k), cvRound(b.y() * k)), colour, thickness, cv::LINE_AA, shift);
}

} // namespace

void draw_wireframe(cv::Mat& image, const Model& model, const Eigen::Matrix2Xf& shape_2d,
                    const cv::Scalar& colour, int thickness)
{
    for (const auto& t : model.triangles)
    {
        for (int e = 0; e < 3; ++e)
        {
            line(image, shape_2d.col(t[static_cast<std::size_t>(e)]),
                 shape_2d.col(t[static_cast<std::size_t>((e + 1) % 3)]), colour, thickness);
        }
    }
}

void draw_fit_overlay(cv::Mat& image, const Model& model, const Eigen::Matrix2Xf& shape_2d,
                      const LandmarkScheme& scheme, const Eigen::Matrix2Xf& landmarks,
                      const OverlayOptions& options)
{
    // Non-frontal (side and inner) triangles dim, frontal ones bright.
    const auto frontal = frontal_triangles(model);
    std::vector<bool> is_frontal(model.triangles.size(), false);
    for (const int t : frontal)
    {
        is_frontal[static_cast<std::size_t>(t)] = true;
    }
    for (int pass = 0; pass < 2; ++pass)
    {
        for (std::size_t i = 0; i < model.triangles.size(); ++i)
        {
            if (is_frontal[i] != (pass == 1))
            {
                continue;
            }
            const auto& t = model.triangles[i];
            const cv::Scalar colour = pass == 1 ? cv::Scalar(230, 200, 40) : cv::Scalar(140, 90, 30);
            for (std::size_t e = 0; e < 3; ++e)
            {
                line(image, shape_2d.col(t[e]), shape_2d.col(t[(e + 1) % 3]), colour, options.line_thickness);
            }
        }
    }
    const int radius = std::max(2, options.line_thickness + 1);
    for (int i = 0; i < scheme.landmark_count && i < landmarks.cols(); ++i)
    {
        const Eigen::Vector2f l = landmarks.col(i);
        if (!std::isfinite(l.x()) || !std::isfinite(l.y()))
        {
            continue;
        }
        const auto& sp = scheme.points[static_cast<std::size_t>(i)];
        if (sp)
        {
            const Eigen::Vector2f f = sp->on(shape_2d);
            line(image, l, f, cv::Scalar(255, 255, 255), 1);
            cv::circle(image, to_cv(f), radius, cv::Scalar(0, 0, 255), -1, cv::LINE_AA);
        }
        cv::circle(image, to_cv(l), radius, sp ? cv::Scalar(0, 220, 0) : cv::Scalar(0, 220, 220), 1,
                   cv::LINE_AA);
        if (options.draw_landmark_ids)
        {
            cv::putText(image, std::to_string(i), to_cv(l) + cv::Point2f(3, -3), cv::FONT_HERSHEY_PLAIN, 0.8,
                        cv::Scalar(0, 255, 0), 1, cv::LINE_AA);
        }
    }
    if (options.draw_vertex_ids)
    {
        for (Eigen::Index v = 0; v < shape_2d.cols(); ++v)
        {
            cv::putText(image, std::to_string(v), to_cv(shape_2d.col(v)), cv::FONT_HERSHEY_PLAIN, 0.7,
                        cv::Scalar(255, 0, 255), 1, cv::LINE_AA);
        }
    }
}

} // namespace facedrive::candide

#include "pipeline/turned_views.hpp"

#include "candide/pose.hpp"
#include "mpeg4/rotation_faps.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace facedrive::pipeline
{

namespace
{

// Twice the signed area of a triangle in a y-up frame (positive counter-clockwise).
float signed_area(const Eigen::Vector2f& a, const Eigen::Vector2f& b, const Eigen::Vector2f& c)
{
    return (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
}

// Bilinear grey value at (x, y), pixel centres at integers, clamped to the image.
float sample_bilinear(const cv::Mat& image, float x, float y)
{
    const float cx = std::clamp(x, 0.0f, static_cast<float>(image.cols - 1));
    const float cy = std::clamp(y, 0.0f, static_cast<float>(image.rows - 1));
    const int x0 = std::min(static_cast<int>(cx), std::max(0, image.cols - 2));
    const int y0 = std::min(static_cast<int>(cy), std::max(0, image.rows - 2));
    const int x1 = std::min(x0 + 1, image.cols - 1);
    const int y1 = std::min(y0 + 1, image.rows - 1);
    const float fx = cx - static_cast<float>(x0);
    const float fy = cy - static_cast<float>(y0);
    const float top = (1 - fx) * image.at<uchar>(y0, x0) + fx * image.at<uchar>(y0, x1);
    const float bottom = (1 - fx) * image.at<uchar>(y1, x0) + fx * image.at<uchar>(y1, x1);
    return (1 - fy) * top + fy * bottom;
}

} // namespace

CameraShape camera_shape(const Eigen::Matrix2Xf& shape, const Eigen::VectorXf& depth_px,
                         const candide::Pose& fit)
{
    CameraShape out;
    out.origin_px = fit.translation_px.cast<float>();
    out.points.resize(3, shape.cols());
    for (Eigen::Index i = 0; i < shape.cols(); ++i)
    {
        out.points(0, i) = shape(0, i) - out.origin_px.x();
        out.points(1, i) = out.origin_px.y() - shape(1, i);
        out.points(2, i) = depth_px(i);
    }
    return out;
}

Eigen::VectorXf candide_depth_px(const candide::FitResult& fit, double depth_scale)
{
    const Eigen::Matrix3d r = candide::rotation_matrix(fit.pose.rotation_rad);
    Eigen::Matrix3Xd p = fit.shape_3d.cast<double>();
    p.row(2) *= depth_scale;
    const Eigen::RowVectorXd z = r.row(2) * p;
    return (fit.pose.scale_px * z.transpose()).cast<float>();
}

CameraShape turn(const CameraShape& shape, const Eigen::Vector2d& pitch_yaw_deg)
{
    const Eigen::Matrix3f r =
        mpeg4::head_rotation(Eigen::Vector3d(pitch_yaw_deg.x(), pitch_yaw_deg.y(), 0) * (M_PI / 180.0))
            .cast<float>();
    return CameraShape{r * shape.points, shape.origin_px};
}

Eigen::Matrix2Xf image_points(const CameraShape& shape)
{
    Eigen::Matrix2Xf out(2, shape.points.cols());
    out.row(0) = shape.points.row(0).array() + shape.origin_px.x();
    out.row(1) = shape.origin_px.y() - shape.points.row(1).array();
    return out;
}

cv::Mat render_turned_view(const cv::Mat& image, const CameraShape& from, const CameraShape& to,
                           std::span<const aam::Triangle> triangles, const Eigen::Matrix2Xf& reference)
{
    CV_Assert(image.type() == CV_8UC1);
    cv::Mat out = image.clone();
    cv::Mat1f depth(image.size(), -std::numeric_limits<float>::infinity());
    const Eigen::Matrix2Xf src = image_points(from);
    const Eigen::Matrix2Xf dst = image_points(to);
    for (const aam::Triangle& t : triangles)
    {
        const auto y_up = [](const Eigen::Matrix3Xf& p, int i) { return Eigen::Vector2f(p(0, i), p(1, i)); };
        const float expected = signed_area(reference.col(t[0]), reference.col(t[1]), reference.col(t[2]));
        const float seen_from =
            signed_area(y_up(from.points, t[0]), y_up(from.points, t[1]), y_up(from.points, t[2]));
        const float seen_to =
            signed_area(y_up(to.points, t[0]), y_up(to.points, t[1]), y_up(to.points, t[2]));
        // Back-facing or edge-on in either view: no texture to take, or none to show.
        if (expected * seen_from <= 0 || expected * seen_to <= 0 || std::abs(seen_to) < 1e-3f)
        {
            continue;
        }
        const Eigen::Vector2f a = dst.col(t[0]);
        const Eigen::Vector2f b = dst.col(t[1]);
        const Eigen::Vector2f c = dst.col(t[2]);
        const float area = signed_area(a, b, c); // image frame (y down): the opposite sign of seen_to
        const int x_lo = std::max(0, static_cast<int>(std::ceil(std::min({a.x(), b.x(), c.x()}))));
        const int x_hi =
            std::min(image.cols - 1, static_cast<int>(std::floor(std::max({a.x(), b.x(), c.x()}))));
        const int y_lo = std::max(0, static_cast<int>(std::ceil(std::min({a.y(), b.y(), c.y()}))));
        const int y_hi =
            std::min(image.rows - 1, static_cast<int>(std::floor(std::max({a.y(), b.y(), c.y()}))));
        constexpr float inside_tolerance = -1e-4f;
        for (int y = y_lo; y <= y_hi; ++y)
        {
            for (int x = x_lo; x <= x_hi; ++x)
            {
                const Eigen::Vector2f p(static_cast<float>(x), static_cast<float>(y));
                const float wa = signed_area(p, b, c) / area;
                const float wb = signed_area(a, p, c) / area;
                const float wc = 1.0f - wa - wb;
                if (wa < inside_tolerance || wb < inside_tolerance || wc < inside_tolerance)
                {
                    continue;
                }
                const float z = wa * to.points(2, t[0]) + wb * to.points(2, t[1]) + wc * to.points(2, t[2]);
                if (z <= depth(y, x))
                {
                    continue;
                }
                depth(y, x) = z;
                const Eigen::Vector2f s = wa * src.col(t[0]) + wb * src.col(t[1]) + wc * src.col(t[2]);
                out.at<uchar>(y, x) = cv::saturate_cast<uchar>(sample_bilinear(image, s.x(), s.y()));
            }
        }
    }
    return out;
}

} // namespace facedrive::pipeline

#include "aam/warp_table.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace facedrive::aam
{

WarpTable build_warp_table(const Eigen::Matrix2Xf& base_shape, const std::vector<Triangle>& triangles,
                           int margin_px)
{
    if (triangles.empty() || triangles.size() > std::numeric_limits<std::uint16_t>::max())
    {
        throw Error("warp table: need 1..65535 triangles, got " + std::to_string(triangles.size()));
    }
    for (const Triangle& t : triangles)
    {
        for (int v : t)
        {
            if (v < 0 || v >= base_shape.cols())
            {
                throw Error("warp table: triangle vertex " + std::to_string(v) + " outside the shape's " +
                            std::to_string(base_shape.cols()) + " vertices");
            }
        }
    }
    WarpTable table;
    table.triangles = triangles;
    // Bounding box of the vertices used by triangles.
    Eigen::Vector2f lo = Eigen::Vector2f::Constant(std::numeric_limits<float>::max());
    Eigen::Vector2f hi = -lo;
    for (const Triangle& t : triangles)
    {
        for (int v : t)
        {
            lo = lo.cwiseMin(base_shape.col(v));
            hi = hi.cwiseMax(base_shape.col(v));
        }
    }
    table.origin = Eigen::Vector2f(std::ceil(-lo.x()) + static_cast<float>(margin_px),
                                   std::ceil(-lo.y()) + static_cast<float>(margin_px));
    table.width = static_cast<int>(std::ceil(hi.x() + table.origin.x())) + margin_px + 1;
    table.height = static_cast<int>(std::ceil(hi.y() + table.origin.y())) + margin_px + 1;

    // Per frame pixel: the first triangle containing it (ties on shared edges go to the lower id).
    std::vector<int> owner(static_cast<std::size_t>(table.width) * table.height, -1);
    std::vector<std::array<float, 3>> bary(owner.size());
    for (std::size_t t = 0; t < triangles.size(); ++t)
    {
        const Eigen::Vector2f a = base_shape.col(triangles[t][0]) + table.origin;
        const Eigen::Vector2f b = base_shape.col(triangles[t][1]) + table.origin;
        const Eigen::Vector2f c = base_shape.col(triangles[t][2]) + table.origin;
        const float det = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
        if (std::abs(det) < 1e-6f)
        {
            continue; // degenerate triangle covers no pixel
        }
        const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a.x(), b.x(), c.x()}))));
        const int x1 =
            std::min(table.width - 1, static_cast<int>(std::ceil(std::max({a.x(), b.x(), c.x()}))));
        const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a.y(), b.y(), c.y()}))));
        const int y1 =
            std::min(table.height - 1, static_cast<int>(std::ceil(std::max({a.y(), b.y(), c.y()}))));
        constexpr float eps = 1e-5f;
        for (int y = y0; y <= y1; ++y)
        {
            for (int x = x0; x <= x1; ++x)
            {
                const float px = static_cast<float>(x) - a.x();
                const float py = static_cast<float>(y) - a.y();
                const float wb = (px * (c.y() - a.y()) - (c.x() - a.x()) * py) / det;
                const float wc = ((b.x() - a.x()) * py - px * (b.y() - a.y())) / det;
                const float wa = 1 - wb - wc;
                const std::size_t index = static_cast<std::size_t>(y) * table.width + x;
                if (wa >= -eps && wb >= -eps && wc >= -eps && owner[index] < 0)
                {
                    owner[index] = static_cast<int>(t);
                    bary[index] = {wa, wb, wc};
                }
            }
        }
    }
    for (std::size_t i = 0; i < owner.size(); ++i)
    {
        if (owner[i] >= 0)
        {
            table.pixel.push_back(static_cast<std::int32_t>(i));
            table.triangle.push_back(static_cast<std::uint16_t>(owner[i]));
            table.weights.push_back(bary[i]);
        }
    }
    if (table.pixel.empty())
    {
        throw Error("warp table: the mesh covers no pixel (shape too small?)");
    }
    return table;
}

namespace
{

inline float sample_bilinear(const cv::Mat& image, float x, float y)
{
    const float max_x = static_cast<float>(image.cols - 1);
    const float max_y = static_cast<float>(image.rows - 1);
    x = std::clamp(x, 0.0f, max_x);
    y = std::clamp(y, 0.0f, max_y);
    const int ix = std::min(static_cast<int>(x), image.cols - 2 < 0 ? 0 : image.cols - 2);
    const int iy = std::min(static_cast<int>(y), image.rows - 2 < 0 ? 0 : image.rows - 2);
    const float fx = x - static_cast<float>(ix);
    const float fy = y - static_cast<float>(iy);
    const float* row0 = image.ptr<float>(iy);
    const float* row1 = image.rows > 1 ? image.ptr<float>(iy + 1) : row0;
    const int ix1 = image.cols > 1 ? ix + 1 : ix;
    const float top = row0[ix] + fx * (row0[ix1] - row0[ix]);
    const float bottom = row1[ix] + fx * (row1[ix1] - row1[ix]);
    return top + fy * (bottom - top);
}

} // namespace

WarpSums warp_image(const cv::Mat& image, const Eigen::Matrix2Xf& shape, const WarpTable& table, float* out)
{
    if (image.type() != CV_32FC1 || image.empty())
    {
        throw Error("warp_image needs a non-empty CV_32FC1 image");
    }
    const float* vertices = shape.data();
    const Triangle* triangles = table.triangles.data();
    const std::uint16_t* tri = table.triangle.data();
    const std::array<float, 3>* weights = table.weights.data();
    const int count = table.pixel_count();
    double sum = 0;
    double sum_squares = 0;
    for (int i = 0; i < count; ++i)
    {
        const Triangle& t = triangles[tri[i]];
        const std::array<float, 3>& w = weights[i];
        const float* v0 = vertices + 2 * t[0];
        const float* v1 = vertices + 2 * t[1];
        const float* v2 = vertices + 2 * t[2];
        const float x = w[0] * v0[0] + w[1] * v1[0] + w[2] * v2[0];
        const float y = w[0] * v0[1] + w[1] * v1[1] + w[2] * v2[1];
        const float value = sample_bilinear(image, x, y);
        out[i] = value;
        sum += value;
        sum_squares += static_cast<double>(value) * value;
    }
    return {sum, sum_squares};
}

Eigen::Matrix2Xf warp_positions(const Eigen::Matrix2Xf& shape, const WarpTable& table)
{
    Eigen::Matrix2Xf out(2, table.pixel_count());
    for (int i = 0; i < table.pixel_count(); ++i)
    {
        const Triangle& t = table.triangles[table.triangle[i]];
        const auto& w = table.weights[i];
        out.col(i) = w[0] * shape.col(t[0]) + w[1] * shape.col(t[1]) + w[2] * shape.col(t[2]);
    }
    return out;
}

cv::Mat to_frame_image(const WarpTable& table, const float* values, float background)
{
    cv::Mat image(table.height, table.width, CV_32FC1, cv::Scalar(background));
    float* data = image.ptr<float>(0);
    for (int i = 0; i < table.pixel_count(); ++i)
    {
        data[table.pixel[i]] = values[i];
    }
    return image;
}

} // namespace facedrive::aam

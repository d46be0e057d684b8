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

// Bilinear reads with border clamping from one CV_32FC1 image, its geometry hoisted out of the pixel loop.
struct BilinearSampler
{
    explicit BilinearSampler(const cv::Mat& image)
        : data(image.ptr<float>(0)), stride(static_cast<std::ptrdiff_t>(image.step1())),
          max_x(static_cast<float>(image.cols - 1)), max_y(static_cast<float>(image.rows - 1)),
          last_ix(std::max(0, image.cols - 2)), last_iy(std::max(0, image.rows - 2)),
          next_x(image.cols > 1 ? 1 : 0), next_y(image.rows > 1 ? stride : 0)
    {
    }

    [[nodiscard]] float operator()(float x, float y) const
    {
        x = std::clamp(x, 0.0f, max_x);
        y = std::clamp(y, 0.0f, max_y);
        const int ix = std::min(static_cast<int>(x), last_ix);
        const int iy = std::min(static_cast<int>(y), last_iy);
        const float fx = x - static_cast<float>(ix);
        const float fy = y - static_cast<float>(iy);
        const float* row0 = data + iy * stride + ix;
        const float* row1 = row0 + next_y;
        const float top = row0[0] + fx * (row0[next_x] - row0[0]);
        const float bottom = row1[0] + fx * (row1[next_x] - row1[0]);
        return top + fy * (bottom - top);
    }

    const float* data;
    std::ptrdiff_t stride;
    float max_x, max_y;
    int last_ix, last_iy, next_x;
    std::ptrdiff_t next_y;
};

} // namespace

WarpSums warp_image(const cv::Mat& image, const Eigen::Matrix2Xf& shape, const WarpTable& table, float* out)
{
    if (image.type() != CV_32FC1 || image.empty())
    {
        throw Error("warp_image needs a non-empty CV_32FC1 image");
    }
    const BilinearSampler sample(image);
    const float* vertices = shape.data();
    const Triangle* triangles = table.triangles.data();
    const std::uint16_t* tri = table.triangle.data();
    const std::array<float, 3>* weights = table.weights.data();
    const int count = table.pixel_count();
    for (int i = 0; i < count; ++i)
    {
        const Triangle& t = triangles[tri[i]];
        const std::array<float, 3>& w = weights[i];
        const float* v0 = vertices + 2 * t[0];
        const float* v1 = vertices + 2 * t[1];
        const float* v2 = vertices + 2 * t[2];
        const float x = w[0] * v0[0] + w[1] * v1[0] + w[2] * v2[0];
        const float y = w[0] * v0[1] + w[1] * v1[1] + w[2] * v2[1];
        out[i] = sample(x, y);
    }
    // The sums apart from the gather, so the sampling loop carries no chain of double additions.
    const Eigen::Map<const Eigen::ArrayXf> values(out, count);
    return {values.cast<double>().sum(), values.cast<double>().square().sum()};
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

namespace
{
float twice_signed_area(const Eigen::Matrix2Xf& shape, const Triangle& t)
{
    const Eigen::Vector2f a = shape.col(t[1]) - shape.col(t[0]);
    const Eigen::Vector2f b = shape.col(t[2]) - shape.col(t[0]);
    return a.x() * b.y() - a.y() * b.x();
}
} // namespace

void triangle_visibility(const Eigen::Matrix2Xf& base_shape, const Eigen::Matrix2Xf& shape,
                         const WarpTable& table, std::vector<float>& weights)
{
    weights.resize(table.triangles.size());
    double kept = 0;
    double base_total = 0;
    for (std::size_t t = 0; t < table.triangles.size(); ++t)
    {
        const float base = twice_signed_area(base_shape, table.triangles[t]);
        const float ratio =
            base != 0 ? std::max(0.0f, twice_signed_area(shape, table.triangles[t]) / base) : 0.0f;
        weights[t] = ratio;
        kept += static_cast<double>(ratio) * std::abs(base);
        base_total += std::abs(base);
    }
    const float mesh_ratio = kept > 0 ? static_cast<float>(kept / base_total) : 1.0f;
    for (float& w : weights)
    {
        w = std::min(1.0f, w / mesh_ratio);
    }
}

float triangle_weighted_rms(const WarpTable& table, const float* values, const std::vector<float>& weights)
{
    double sum = 0;
    double total = 0;
    for (std::size_t i = 0; i < table.triangle.size(); ++i)
    {
        const double w = weights[table.triangle[i]];
        sum += w * values[i] * values[i];
        total += w;
    }
    return total > 0 ? static_cast<float>(std::sqrt(sum / total)) : std::numeric_limits<float>::infinity();
}

} // namespace facedrive::aam

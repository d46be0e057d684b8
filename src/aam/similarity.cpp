#include "aam/similarity.hpp"

#include <cmath>

namespace facedrive::aam
{

float Similarity::scale() const
{
    return std::hypot(1.0f + a, b);
}

float Similarity::angle_rad() const
{
    return std::atan2(b, 1.0f + a);
}

Similarity Similarity::from_scale_angle(float scale, float angle_rad, float tx, float ty)
{
    return Similarity{scale * std::cos(angle_rad) - 1.0f, scale * std::sin(angle_rad), tx, ty};
}

Eigen::Vector2f Similarity::apply(const Eigen::Vector2f& p) const
{
    return {(1 + a) * p.x() - b * p.y() + tx, b * p.x() + (1 + a) * p.y() + ty};
}

Eigen::Matrix2Xf Similarity::apply(const Eigen::Matrix2Xf& points) const
{
    Eigen::Matrix2f m;
    m << 1 + a, -b, b, 1 + a;
    return (m * points).colwise() + Eigen::Vector2f(tx, ty);
}

Similarity Similarity::inverse() const
{
    const float c = 1 + a;
    const float det = c * c + b * b;
    const float ic = c / det;
    const float ib = -b / det;
    // inverse linear part [ic -ib; ib ic], translation -(L^-1 t)
    return Similarity{ic - 1, ib, -(ic * tx - ib * ty), -(ib * tx + ic * ty)};
}

Similarity Similarity::operator*(const Similarity& o) const
{
    const float c1 = 1 + a;
    const float c2 = 1 + o.a;
    const float c = c1 * c2 - b * o.b;
    const float s = c1 * o.b + b * c2;
    const Eigen::Vector2f t = apply(Eigen::Vector2f(o.tx, o.ty));
    return Similarity{c - 1, s, t.x(), t.y()};
}

void Similarity::apply_into(const Eigen::Matrix2Xf& points, Eigen::Matrix2Xf& out) const
{
    const float c = 1 + a;
    for (Eigen::Index i = 0; i < points.cols(); ++i)
    {
        const float x = points(0, i);
        const float y = points(1, i);
        out(0, i) = c * x - b * y + tx;
        out(1, i) = b * x + c * y + ty;
    }
}

// Plain loops in double rather than Eigen reductions: the tracker calls this every iteration, and the loops
// make it obvious that nothing is allocated (tests/aam/similarity_test.cpp counts).
Similarity align_similarity(const Eigen::Matrix2Xf& from, const Eigen::Matrix2Xf& to)
{
    const Eigen::Index n = from.cols();
    double fx = 0, fy = 0, tx = 0, ty = 0;
    for (Eigen::Index i = 0; i < n; ++i)
    {
        fx += from(0, i);
        fy += from(1, i);
        tx += to(0, i);
        ty += to(1, i);
    }
    fx /= static_cast<double>(n);
    fy /= static_cast<double>(n);
    tx /= static_cast<double>(n);
    ty /= static_cast<double>(n);
    double sxx = 0, c = 0, s = 0;
    for (Eigen::Index i = 0; i < n; ++i)
    {
        const double ax = from(0, i) - fx;
        const double ay = from(1, i) - fy;
        const double bx = to(0, i) - tx;
        const double by = to(1, i) - ty;
        sxx += ax * ax + ay * ay;
        c += ax * bx + ay * by;
        s += ax * by - ay * bx;
    }
    c = sxx > 0 ? c / sxx : 1;
    s = sxx > 0 ? s / sxx : 0;
    return Similarity{static_cast<float>(c - 1), static_cast<float>(s),
                      static_cast<float>(tx - (c * fx - s * fy)), static_cast<float>(ty - (s * fx + c * fy))};
}

} // namespace facedrive::aam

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

Similarity align_similarity(const Eigen::Matrix2Xf& from, const Eigen::Matrix2Xf& to)
{
    const Eigen::Vector2d mf = from.cast<double>().rowwise().mean();
    const Eigen::Vector2d mt = to.cast<double>().rowwise().mean();
    double sxx = 0;
    double num_c = 0;
    double num_s = 0;
    for (Eigen::Index i = 0; i < from.cols(); ++i)
    {
        const Eigen::Vector2d f = from.col(i).cast<double>() - mf;
        const Eigen::Vector2d t = to.col(i).cast<double>() - mt;
        sxx += f.squaredNorm();
        num_c += f.x() * t.x() + f.y() * t.y();
        num_s += f.x() * t.y() - f.y() * t.x();
    }
    const double c = sxx > 0 ? num_c / sxx : 1.0;
    const double s = sxx > 0 ? num_s / sxx : 0.0;
    const double tx = mt.x() - (c * mf.x() - s * mf.y());
    const double ty = mt.y() - (s * mf.x() + c * mf.y());
    return Similarity{static_cast<float>(c - 1), static_cast<float>(s), static_cast<float>(tx),
                      static_cast<float>(ty)};
}

} // namespace facedrive::aam

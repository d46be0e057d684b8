// 2D similarity transforms in the (a, b, tx, ty) parameterisation of Matthews & Baker 2004 (section 4.2):
// x' = (1 + a) x - b y + tx,  y' = b x + (1 + a) y + ty.
#pragma once

#include <Eigen/Core>

namespace facedrive::aam
{

struct Similarity
{
    float a = 0;  // (scale * cos(angle)) - 1
    float b = 0;  // scale * sin(angle)
    float tx = 0; // translation, pixels
    float ty = 0;

    [[nodiscard]] float scale() const;
    [[nodiscard]] float angle_rad() const;
    [[nodiscard]] static Similarity from_scale_angle(float scale, float angle_rad, float tx, float ty);
    [[nodiscard]] Eigen::Vector2f apply(const Eigen::Vector2f& point) const;
    [[nodiscard]] Eigen::Matrix2Xf apply(const Eigen::Matrix2Xf& points) const;
    // apply() into a matrix the caller owns (same size as points; may not alias it): allocates nothing.
    void apply_into(const Eigen::Matrix2Xf& points, Eigen::Matrix2Xf& out) const;
    [[nodiscard]] Similarity inverse() const;
    // (this * other)(x) = this(other(x)).
    [[nodiscard]] Similarity operator*(const Similarity& other) const;
};

// The least-squares similarity T with T(from) ~ to (points in corresponding columns, equal weight).
// Allocates nothing (the fitter calls it every iteration).
[[nodiscard]] Similarity align_similarity(const Eigen::Matrix2Xf& from, const Eigen::Matrix2Xf& to);

} // namespace facedrive::aam

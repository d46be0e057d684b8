// Point distribution model of a 2D triangulated shape (Cootes et al. 1995; Matthews & Baker 2004,
// section 2.1 and 4.2): generalised Procrustes alignment, PCA with a retained-variance threshold, and the
// four similarity vectors orthonormalised together with the shape modes, so that
//   s = N(s0 + S p; q),   S (modes) orthonormal and orthogonal to Q (the similarity basis at s0).
// Shapes are 2 x N (column i = vertex i); as vectors they are interleaved (x0, y0, x1, y1, ...), which is
// the memory layout of Eigen::Matrix2Xf.
#pragma once

#include "aam/similarity.hpp"

#include <Eigen/Core>
#include <array>
#include <vector>

namespace facedrive::aam
{

using Triangle = std::array<int, 3>;

struct ShapeModel
{
    Eigen::Matrix2Xf mean;     // s0, centred on the origin, reference-frame pixels
    Eigen::MatrixXf modes;     // 2N x k, orthonormal columns, orthogonal to `similarity_basis`
    Eigen::VectorXf variances; // k, training variance of each mode's coefficient (px^2)
    Eigen::Matrix<float, Eigen::Dynamic, 4> similarity_basis; // 2N x 4 orthonormal: scale, rotation, x, y
    std::vector<Triangle> triangles;                          // vertex ids of the warp's triangles
    float retained_variance = 0; // fraction of the aligned shapes' variance the modes keep

    [[nodiscard]] int vertex_count() const { return static_cast<int>(mean.cols()); }
    [[nodiscard]] int mode_count() const { return static_cast<int>(modes.cols()); }

    // T(s0 + S p).
    [[nodiscard]] Eigen::Matrix2Xf instance(const Similarity& pose, const Eigen::VectorXf& params) const;
    // The inverse of instance() up to what the modes cannot express: T = align(s0 -> shape), then
    // p = S^T (T^-1(shape) - s0).
    void project(const Eigen::Matrix2Xf& shape, Similarity& pose, Eigen::VectorXf& params) const;
    // The same model in a frame scaled by `factor` (mean and variances scaled; bases unchanged).
    [[nodiscard]] ShapeModel scaled(float factor) const;
};

struct ShapeModelOptions
{
    double retained_variance = 0.95; // keep the fewest modes reaching this fraction
    int max_modes = 15;
    float mean_width_px = 96; // width (x extent) of s0
};

// Generalised Procrustes: aligns every shape by a similarity onto their common mean (unit size,
// centred); returns the aligned shapes and writes the mean.
[[nodiscard]] std::vector<Eigen::Matrix2Xf> procrustes_align(const std::vector<Eigen::Matrix2Xf>& shapes,
                                                             Eigen::Matrix2Xf& mean, int iterations = 10);

// Builds the model from >= 2 training shapes (all with the same vertex count). Throws Error otherwise.
[[nodiscard]] ShapeModel build_shape_model(const std::vector<Eigen::Matrix2Xf>& shapes,
                                           std::vector<Triangle> triangles, const ShapeModelOptions& options);

// The 2N x 4 orthonormal similarity basis at `mean` (Gram-Schmidt of s0, rotated s0, x and y shifts).
[[nodiscard]] Eigen::Matrix<float, Eigen::Dynamic, 4> similarity_basis(const Eigen::Matrix2Xf& mean);

} // namespace facedrive::aam

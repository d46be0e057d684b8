// PCA of a few high-dimensional samples through their Gram matrix (samples x samples), as both the shape
// and the appearance models need it: the fewest modes reaching a retained-variance fraction, re-
// orthonormalised (optionally against a basis that must be excluded first).
#pragma once

#include <Eigen/Core>

namespace facedrive::aam::detail
{

struct PcaModes
{
    Eigen::MatrixXd modes;     // D x k, orthonormal
    Eigen::VectorXd variances; // k, variance of the samples' coefficients
    double retained = 0;       // fraction of the total variance the k modes keep
};

// x: D x samples, already centred. `exclude` (D x e, orthonormal, may be empty) is projected out of the
// modes before they are orthonormalised among themselves.
[[nodiscard]] PcaModes gram_pca(const Eigen::MatrixXd& x, double retained_variance, int max_modes,
                                const Eigen::MatrixXd& exclude = {});

} // namespace facedrive::aam::detail

// Precomputation for Project-Out Inverse Compositional fitting (Matthews & Baker 2004, section 4.3 and
// figure 6; the menpofit ProjectOutInverseCompositional._precompute recipe): the gradient of A0 in the
// reference frame, the steepest-descent images SD_j = grad(A0) . dW/dp_j at p = 0 for the 4 similarity +
// k shape parameters, with span{1, A0, A_1..A_m} projected out of them, and the update matrix
// R = H^-1 SD^T (H = SD^T SD), so that a fitting iteration is dp = R * (I(W(x;p)) - A0).
// Projecting out the constant image and A0 as well makes R blind to the image's brightness offset and
// gain, which the fitter then removes by scaling the residual.
#pragma once

#include "aam/appearance_model.hpp"
#include "aam/shape_model.hpp"
#include "aam/warp_table.hpp"

#include <Eigen/Core>

namespace facedrive::aam
{

using RowMajorMatrixXf = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// d A0 / dx and d A0 / dy at every masked pixel (2 x M): central differences inside the mask, one-sided at
// its border.
[[nodiscard]] Eigen::Matrix2Xf appearance_gradient(const WarpTable& table, const Eigen::VectorXf& mean);

// dW/dp_j at every masked pixel for the combined basis [Q S] (column j of the 2N x n basis): 2 x M per
// parameter, stacked as a 2M x n matrix (rows 2i, 2i+1 = pixel i's x, y).
[[nodiscard]] Eigen::MatrixXf warp_jacobian(const WarpTable& table, const Eigen::MatrixXf& basis);

// The orthonormal M x (m + 2) basis of span{1, A0, A_1..A_m} that POIC projects out.
[[nodiscard]] Eigen::MatrixXf projected_out_basis(const AppearanceModel& appearance);

// The n x M update matrix R (n = 4 + shape modes), float, row-major.
[[nodiscard]] RowMajorMatrixXf poic_update_matrix(const ShapeModel& shape, const WarpTable& table,
                                                  const AppearanceModel& appearance);

// [Q S]: the 2N x (4 + k) combined orthonormal shape basis.
[[nodiscard]] Eigen::MatrixXf combined_basis(const ShapeModel& shape);

} // namespace facedrive::aam

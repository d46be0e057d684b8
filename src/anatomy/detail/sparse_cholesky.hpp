// A sparse Cholesky factorisation for the tissue solver: CHOLMOD's supernodal factorisation (fast on the
// layered skin's fill-in), copied out as a plain lower-triangular factor so that solving is const and safe
// from several threads at once.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

namespace facedrive::anatomy::detail
{

class SparseCholesky
{
public:
    // `lower`: the lower triangle (with diagonal) of a symmetric positive definite matrix. Throws Error
    // when it is not positive definite.
    explicit SparseCholesky(const Eigen::SparseMatrix<double>& lower);

    // Solves A x = b.
    [[nodiscard]] Eigen::VectorXd solve(const Eigen::VectorXd& b) const;
    [[nodiscard]] Eigen::Index size() const noexcept { return factor_.rows(); }
    [[nodiscard]] Eigen::Index factor_nonzeros() const noexcept { return factor_.nonZeros(); }

private:
    Eigen::SparseMatrix<double> factor_; // L with P A P^T = L L^T
    std::vector<int> permutation_;       // row k of P A is row permutation_[k] of A
};

} // namespace facedrive::anatomy::detail

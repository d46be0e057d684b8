// A sparse Cholesky factorisation for the tissue solver: CHOLMOD's simplicial factorisation after its
// fill-reducing ordering, copied out as a plain lower-triangular factor so that solving is const and safe
// from several threads at once. Simplicial rather than supernodal: the solver factors hundreds of small
// regions, where the supernodal code's OpenMP team (4 threads, fixed in the Debian build) and reference
// BLAS cost more than they save (ICT synthesis on one thread: 52 s supernodal, 24 s simplicial).
// The ordering and symbolic analysis are kept: refactored() factors new values on the same pattern (the
// contact penalties only add to the diagonal) without analysing the matrix again.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>
#include <vector>

namespace facedrive::anatomy::detail
{

struct CholmodSymbolic; // CHOLMOD's ordering and symbolic analysis of one pattern (read-only once made)

class SparseCholesky
{
public:
    // `lower`: the lower triangle (with diagonal) of a symmetric positive definite matrix. Throws Error
    // when it is not positive definite.
    explicit SparseCholesky(const Eigen::SparseMatrix<double>& lower);

    // The factor of `lower`, which must have the sparsity pattern of the matrix this one was made from
    // (compressed, same nonzeros); reuses its ordering and symbolic analysis. Throws Error like the
    // constructor. Thread-safe.
    [[nodiscard]] SparseCholesky refactored(const Eigen::SparseMatrix<double>& lower) const;

    // Solves A X = B for the three columns of B at once: one pass over the factor serves x, y and z, which
    // matters because the solve is bound by reading the factor from memory. `x` may not alias `b`; `work`
    // is scratch (3 n doubles, grown once). Allocates nothing when x and work already have their sizes.
    void solve(const Eigen::MatrixX3d& b, Eigen::MatrixX3d& x, std::vector<double>& work) const;
    [[nodiscard]] Eigen::MatrixX3d solve(const Eigen::MatrixX3d& b) const;

    [[nodiscard]] Eigen::Index size() const noexcept
    {
        return static_cast<Eigen::Index>(permutation_.size());
    }
    // About how many three-column solves one factorisation of this pattern costs (its flops over a solve's).
    [[nodiscard]] double refactor_cost_in_solves() const noexcept;
    [[nodiscard]] Eigen::Index factor_nonzeros() const noexcept
    {
        return static_cast<Eigen::Index>(values_.size());
    }

private:
    SparseCholesky(std::shared_ptr<const CholmodSymbolic> symbolic, const Eigen::SparseMatrix<double>& lower);
    void factor(const Eigen::SparseMatrix<double>& lower);

    std::shared_ptr<const CholmodSymbolic> symbolic_;
    // L with P A P^T = L L^T, compressed by columns; each column's diagonal entry comes first.
    std::vector<int> column_start_;
    std::vector<int> row_;
    std::vector<double> values_;
    std::vector<int> permutation_; // row k of P A is row permutation_[k] of A
};

} // namespace facedrive::anatomy::detail

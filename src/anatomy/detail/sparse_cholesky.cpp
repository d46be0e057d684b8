// CHOLMOD factorisation, copied out as a simplicial factor.
#include "anatomy/detail/sparse_cholesky.hpp"

#include "core/error.hpp"

#include <Eigen/SparseCore>
#include <cholmod.h>

namespace facedrive::anatomy::detail
{
namespace
{
// Owns a cholmod_common for the lifetime of one factorisation.
struct Common
{
    cholmod_common c{};
    Common()
    {
        cholmod_start(&c);
        c.supernodal = CHOLMOD_SUPERNODAL;
        c.print = 0;
    }
    ~Common() { cholmod_finish(&c); }
    Common(const Common&) = delete;
    Common& operator=(const Common&) = delete;
};
} // namespace

SparseCholesky::SparseCholesky(const Eigen::SparseMatrix<double>& lower)
{
    Eigen::SparseMatrix<double> a = lower;
    a.makeCompressed();
    Common common;
    cholmod_sparse view{};
    view.nrow = view.ncol = static_cast<std::size_t>(a.rows());
    view.nzmax = static_cast<std::size_t>(a.nonZeros());
    view.p = a.outerIndexPtr();
    view.i = a.innerIndexPtr();
    view.x = a.valuePtr();
    view.stype = -1; // lower triangle stored
    view.itype = CHOLMOD_INT;
    view.xtype = CHOLMOD_REAL;
    view.dtype = CHOLMOD_DOUBLE;
    view.sorted = 1;
    view.packed = 1;
    cholmod_factor* f = cholmod_analyze(&view, &common.c);
    if (f == nullptr)
    {
        throw Error("anatomy: CHOLMOD could not analyse the tissue system");
    }
    cholmod_factorize(&view, f, &common.c);
    const bool ok = common.c.status == CHOLMOD_OK && f->minor == f->n;
    if (ok)
    {
        cholmod_change_factor(CHOLMOD_REAL, /*to_ll=*/1, /*to_super=*/0, /*to_packed=*/1, /*to_monotonic=*/1,
                              f, &common.c);
    }
    if (!ok || common.c.status != CHOLMOD_OK)
    {
        cholmod_free_factor(&f, &common.c);
        throw Error(
            "anatomy: the tissue system is not positive definite (a skin region without attachment?)");
    }
    const auto n = static_cast<Eigen::Index>(f->n);
    const auto* p = static_cast<const int*>(f->p);
    const auto* i = static_cast<const int*>(f->i);
    const auto* x = static_cast<const double*>(f->x);
    const auto* perm = static_cast<const int*>(f->Perm);
    factor_ = Eigen::Map<const Eigen::SparseMatrix<double, Eigen::ColMajor, int>>(n, n, p[n], p, i, x);
    permutation_.assign(perm, perm + n);
    cholmod_free_factor(&f, &common.c);
}

Eigen::VectorXd SparseCholesky::solve(const Eigen::VectorXd& b) const
{
    const auto n = factor_.rows();
    Eigen::VectorXd y(n);
    for (Eigen::Index k = 0; k < n; ++k)
    {
        y[k] = b[permutation_[static_cast<std::size_t>(k)]];
    }
    factor_.triangularView<Eigen::Lower>().solveInPlace(y);
    factor_.transpose().triangularView<Eigen::Upper>().solveInPlace(y);
    Eigen::VectorXd x(n);
    for (Eigen::Index k = 0; k < n; ++k)
    {
        x[permutation_[static_cast<std::size_t>(k)]] = y[k];
    }
    return x;
}

} // namespace facedrive::anatomy::detail

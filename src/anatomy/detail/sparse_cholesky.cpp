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
        c.supernodal = CHOLMOD_SIMPLICIAL;
        c.final_ll = 1;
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
    const auto n = static_cast<std::size_t>(f->n);
    const auto* p = static_cast<const int*>(f->p);
    const auto* i = static_cast<const int*>(f->i);
    const auto* x = static_cast<const double*>(f->x);
    const auto* perm = static_cast<const int*>(f->Perm);
    column_start_.assign(p, p + n + 1);
    row_.assign(i, i + p[n]);
    values_.assign(x, x + p[n]);
    permutation_.assign(perm, perm + n);
    cholmod_free_factor(&f, &common.c);
}

Eigen::MatrixX3d SparseCholesky::solve(const Eigen::MatrixX3d& b) const
{
    const std::size_t n = permutation_.size();
    // Interleaved x, y, z per row so that each factor entry updates three contiguous values.
    std::vector<double> y(3 * n);
    for (std::size_t k = 0; k < n; ++k)
    {
        const auto r = static_cast<Eigen::Index>(permutation_[k]);
        y[3 * k] = b(r, 0);
        y[3 * k + 1] = b(r, 1);
        y[3 * k + 2] = b(r, 2);
    }
    for (std::size_t j = 0; j < n; ++j) // L y = b
    {
        const int begin = column_start_[j], end = column_start_[j + 1];
        const double inv = 1.0 / values_[static_cast<std::size_t>(begin)];
        double* yj = &y[3 * j];
        yj[0] *= inv;
        yj[1] *= inv;
        yj[2] *= inv;
        for (int e = begin + 1; e < end; ++e)
        {
            const double l = values_[static_cast<std::size_t>(e)];
            double* yi = &y[3 * static_cast<std::size_t>(row_[static_cast<std::size_t>(e)])];
            yi[0] -= l * yj[0];
            yi[1] -= l * yj[1];
            yi[2] -= l * yj[2];
        }
    }
    for (std::size_t j = n; j-- > 0;) // L^T x = y
    {
        const int begin = column_start_[j], end = column_start_[j + 1];
        double s0 = y[3 * j], s1 = y[3 * j + 1], s2 = y[3 * j + 2];
        for (int e = begin + 1; e < end; ++e)
        {
            const double l = values_[static_cast<std::size_t>(e)];
            const double* yi = &y[3 * static_cast<std::size_t>(row_[static_cast<std::size_t>(e)])];
            s0 -= l * yi[0];
            s1 -= l * yi[1];
            s2 -= l * yi[2];
        }
        const double inv = 1.0 / values_[static_cast<std::size_t>(begin)];
        y[3 * j] = s0 * inv;
        y[3 * j + 1] = s1 * inv;
        y[3 * j + 2] = s2 * inv;
    }
    Eigen::MatrixX3d out(static_cast<Eigen::Index>(n), 3);
    for (std::size_t k = 0; k < n; ++k)
    {
        const auto r = static_cast<Eigen::Index>(permutation_[k]);
        out(r, 0) = y[3 * k];
        out(r, 1) = y[3 * k + 1];
        out(r, 2) = y[3 * k + 2];
    }
    return out;
}

} // namespace facedrive::anatomy::detail

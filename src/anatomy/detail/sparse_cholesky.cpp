// CHOLMOD factorisation, copied out as a simplicial factor; the symbolic analysis is kept for refactoring.
#include "anatomy/detail/sparse_cholesky.hpp"

#include "core/error.hpp"

#include <Eigen/SparseCore>
#include <algorithm>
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

// A CHOLMOD view of a compressed lower triangle (CHOLMOD does not write to the matrix it factors).
cholmod_sparse view_of(const Eigen::SparseMatrix<double>& a)
{
    cholmod_sparse view{};
    view.nrow = view.ncol = static_cast<std::size_t>(a.rows());
    view.nzmax = static_cast<std::size_t>(a.nonZeros());
    view.p = const_cast<int*>(a.outerIndexPtr());
    view.i = const_cast<int*>(a.innerIndexPtr());
    view.x = const_cast<double*>(a.valuePtr());
    view.stype = -1; // lower triangle stored
    view.itype = CHOLMOD_INT;
    view.xtype = CHOLMOD_REAL;
    view.dtype = CHOLMOD_DOUBLE;
    view.sorted = 1;
    view.packed = 1;
    return view;
}
} // namespace

struct CholmodSymbolic
{
    Common common;
    cholmod_factor* factor = nullptr;
    std::vector<int> outer; // the analysed pattern, to check that a refactored matrix has it
    std::vector<int> inner;
    ~CholmodSymbolic() { cholmod_free_factor(&factor, &common.c); }
};

SparseCholesky::SparseCholesky(const Eigen::SparseMatrix<double>& lower)
{
    Eigen::SparseMatrix<double> a = lower;
    a.makeCompressed();
    auto symbolic = std::make_shared<CholmodSymbolic>();
    cholmod_sparse view = view_of(a);
    symbolic->factor = cholmod_analyze(&view, &symbolic->common.c);
    if (symbolic->factor == nullptr)
    {
        throw Error("anatomy: CHOLMOD could not analyse the tissue system");
    }
    symbolic->outer.assign(a.outerIndexPtr(), a.outerIndexPtr() + a.outerSize() + 1);
    symbolic->inner.assign(a.innerIndexPtr(), a.innerIndexPtr() + a.nonZeros());
    symbolic_ = std::move(symbolic);
    factor(a);
}

SparseCholesky::SparseCholesky(std::shared_ptr<const CholmodSymbolic> symbolic,
                               const Eigen::SparseMatrix<double>& lower)
    : symbolic_(std::move(symbolic))
{
    factor(lower);
}

SparseCholesky SparseCholesky::refactored(const Eigen::SparseMatrix<double>& lower) const
{
    const auto& s = *symbolic_;
    if (!lower.isCompressed() || lower.rows() != size() || lower.cols() != size() ||
        lower.nonZeros() != static_cast<Eigen::Index>(s.inner.size()) ||
        !std::equal(s.outer.begin(), s.outer.end(), lower.outerIndexPtr()) ||
        !std::equal(s.inner.begin(), s.inner.end(), lower.innerIndexPtr()))
    {
        throw Error("anatomy: a refactored tissue system must keep the analysed sparsity pattern");
    }
    return SparseCholesky(symbolic_, lower);
}

void SparseCholesky::factor(const Eigen::SparseMatrix<double>& lower)
{
    Common common;
    cholmod_sparse view = view_of(lower);
    // The numeric factorisation fills a copy of the shared symbolic factor, so threads never share one.
    cholmod_factor* f = cholmod_copy_factor(symbolic_->factor, &common.c);
    if (f == nullptr)
    {
        throw Error("anatomy: CHOLMOD could not copy the symbolic factor of the tissue system");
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

double SparseCholesky::refactor_cost_in_solves() const noexcept
{
    // A left-looking factorisation does about count^2 multiply-adds per column of `count` entries; a
    // three-column solve reads every entry twice (forward, backward) for three multiply-adds each time.
    double factor = 0;
    for (std::size_t j = 0; j + 1 < column_start_.size(); ++j)
    {
        const double count = column_start_[j + 1] - column_start_[j];
        factor += count * count;
    }
    return values_.empty() ? 0.0 : factor / (6.0 * static_cast<double>(values_.size()));
}

Eigen::MatrixX3d SparseCholesky::solve(const Eigen::MatrixX3d& b) const
{
    Eigen::MatrixX3d x;
    std::vector<double> work;
    solve(b, x, work);
    return x;
}

void SparseCholesky::solve(const Eigen::MatrixX3d& b, Eigen::MatrixX3d& x, std::vector<double>& work) const
{
    const std::size_t n = permutation_.size();
    // Interleaved x, y, z per row so that each factor entry updates three contiguous values.
    work.resize(3 * n);
    double* y = work.data();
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
    x.resize(static_cast<Eigen::Index>(n), 3);
    for (std::size_t k = 0; k < n; ++k)
    {
        const auto r = static_cast<Eigen::Index>(permutation_[k]);
        x(r, 0) = y[3 * k];
        x(r, 1) = y[3 * k + 1];
        x(r, 2) = y[3 * k + 2];
    }
}

} // namespace facedrive::anatomy::detail

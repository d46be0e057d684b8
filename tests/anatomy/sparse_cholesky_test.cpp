// The tissue solver's sparse Cholesky factor: solves, refactoring on the analysed pattern, no allocation.
#include "anatomy/detail/sparse_cholesky.hpp"
#include "core/error.hpp"
#include "support/allocation_counter.hpp"

#include <gtest/gtest.h>
#include <vector>

namespace
{
using facedrive::anatomy::detail::SparseCholesky;

// The lower triangle of a chain of springs (2D grid, 4-neighbours), each point also tied to the ground.
Eigen::SparseMatrix<double> grid_stiffness(int side, double ground)
{
    const int n = side * side;
    std::vector<Eigen::Triplet<double>> t;
    std::vector<double> diagonal(static_cast<std::size_t>(n), ground);
    auto spring = [&](int a, int b, double w)
    {
        diagonal[static_cast<std::size_t>(a)] += w;
        diagonal[static_cast<std::size_t>(b)] += w;
        t.emplace_back(std::max(a, b), std::min(a, b), -w);
    };
    for (int y = 0; y < side; ++y)
    {
        for (int x = 0; x < side; ++x)
        {
            const int i = y * side + x;
            if (x + 1 < side)
            {
                spring(i, i + 1, 1.0 + 0.1 * x);
            }
            if (y + 1 < side)
            {
                spring(i, i + side, 1.0 + 0.05 * y);
            }
        }
    }
    for (int i = 0; i < n; ++i)
    {
        t.emplace_back(i, i, diagonal[static_cast<std::size_t>(i)]);
    }
    Eigen::SparseMatrix<double> k(n, n);
    k.setFromTriplets(t.begin(), t.end());
    k.makeCompressed();
    return k;
}

Eigen::SparseMatrix<double> full(const Eigen::SparseMatrix<double>& lower)
{
    Eigen::SparseMatrix<double> upper = lower.transpose();
    Eigen::SparseMatrix<double> a = lower + upper;
    a.diagonal() = lower.diagonal();
    return a;
}

TEST(AnatomySparseCholesky, SolvesThreeRightHandSides)
{
    const auto k = grid_stiffness(12, 0.01);
    const SparseCholesky factor(k);
    const Eigen::MatrixX3d b = Eigen::MatrixX3d::Random(k.rows(), 3);
    const Eigen::MatrixX3d x = factor.solve(b);
    EXPECT_LT((full(k) * x - b).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(AnatomySparseCholesky, RefactorsNewValuesOnTheAnalysedPattern)
{
    const auto k = grid_stiffness(12, 0.01);
    const SparseCholesky factor(k);
    Eigen::SparseMatrix<double> stiffer = k;
    for (Eigen::Index i = 0; i < stiffer.rows(); i += 7)
    {
        stiffer.coeffRef(i, i) += 5.0; // as a contact penalty adds to the diagonal
    }
    const SparseCholesky refactored = factor.refactored(stiffer);
    const SparseCholesky fresh(stiffer);
    const Eigen::MatrixX3d b = Eigen::MatrixX3d::Random(k.rows(), 3);
    const Eigen::MatrixX3d x = refactored.solve(b);
    EXPECT_LT((full(stiffer) * x - b).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((x - fresh.solve(b)).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_GT(factor.refactor_cost_in_solves(), 0.0);
}

TEST(AnatomySparseCholesky, RefusesAnotherPattern)
{
    const SparseCholesky factor(grid_stiffness(6, 0.01));
    EXPECT_THROW(static_cast<void>(factor.refactored(grid_stiffness(7, 0.01))), facedrive::Error);
    Eigen::SparseMatrix<double> more = grid_stiffness(6, 0.01);
    more.insert(20, 3) = -0.5; // an entry the analysed matrix does not have
    more.coeffRef(20, 20) += 1.0;
    more.makeCompressed();
    EXPECT_THROW(static_cast<void>(factor.refactored(more)), facedrive::Error);
}

TEST(AnatomySparseCholesky, SolvingIntoSizedBuffersAllocatesNothing)
{
    FACEDRIVE_REQUIRE_ALLOCATION_COUNTING();
    const auto k = grid_stiffness(10, 0.01);
    const SparseCholesky factor(k);
    const Eigen::MatrixX3d b = Eigen::MatrixX3d::Random(k.rows(), 3);
    Eigen::MatrixX3d x;
    std::vector<double> work;
    factor.solve(b, x, work); // sizes the buffers
    const Eigen::MatrixX3d first = x;
    const facedrive::testing::AllocationCounter counter;
    factor.solve(b, x, work);
    EXPECT_EQ(counter.count(), 0u);
    EXPECT_EQ(x, first);
}

} // namespace

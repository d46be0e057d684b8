// The 2D similarity (aam/similarity.hpp): least-squares alignment recovers a known transform, the in-place
// apply matches the allocating one, and neither allocates (the fitter runs them every iteration).
#include "aam/similarity.hpp"
#include "support/allocation_counter.hpp"

#include <gtest/gtest.h>
#include <random>

namespace facedrive::aam
{
namespace
{

Eigen::Matrix2Xf random_points(int count, unsigned seed)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
    Eigen::Matrix2Xf points(2, count);
    for (int i = 0; i < count; ++i)
        points.col(i) = Eigen::Vector2f(40 * unit(rng), 30 * unit(rng));
    return points;
}

TEST(Similarity, AlignmentRecoversAKnownTransform)
{
    const Eigen::Matrix2Xf from = random_points(30, 1);
    const Similarity truth = Similarity::from_scale_angle(1.7f, -0.4f, 120, -35);
    const Similarity found = align_similarity(from, truth.apply(from));
    EXPECT_NEAR(found.scale(), 1.7f, 1e-5f);
    EXPECT_NEAR(found.angle_rad(), -0.4f, 1e-5f);
    EXPECT_NEAR(found.tx, 120, 1e-3f);
    EXPECT_NEAR(found.ty, -35, 1e-3f);
}

TEST(Similarity, AlignmentIsTheLeastSquaresFitUnderNoise)
{
    // Noise on the target points must not bias the fit: the residual of the fit is smaller than that of
    // the true transform, and the two are close.
    const Eigen::Matrix2Xf from = random_points(200, 2);
    const Similarity truth = Similarity::from_scale_angle(0.8f, 0.25f, 10, 5);
    const Eigen::Matrix2Xf to = truth.apply(from) + random_points(200, 3) * 0.02f;
    const Similarity found = align_similarity(from, to);
    const float fit_residual = (found.apply(from) - to).squaredNorm();
    const float true_residual = (truth.apply(from) - to).squaredNorm();
    EXPECT_LE(fit_residual, true_residual);
    EXPECT_NEAR(found.scale(), 0.8f, 2e-3f);
    EXPECT_NEAR(found.angle_rad(), 0.25f, 2e-3f);
}

TEST(Similarity, ApplyIntoMatchesApply)
{
    const Eigen::Matrix2Xf points = random_points(25, 4);
    const Similarity t = Similarity::from_scale_angle(1.3f, 0.7f, -4, 9);
    Eigen::Matrix2Xf out(2, points.cols());
    t.apply_into(points, out);
    EXPECT_LT((out - t.apply(points)).cwiseAbs().maxCoeff(), 1e-4f);
}

TEST(Similarity, AlignAndApplyIntoAllocateNothing)
{
    FACEDRIVE_REQUIRE_ALLOCATION_COUNTING();
    const Eigen::Matrix2Xf from = random_points(113, 5);
    const Eigen::Matrix2Xf to = Similarity::from_scale_angle(1.1f, 0.1f, 3, 4).apply(from);
    Eigen::Matrix2Xf out(2, from.cols());
    const testing::AllocationCounter counter;
    const Similarity t = align_similarity(from, to);
    t.inverse().apply_into(to, out);
    EXPECT_EQ(counter.count(), 0u);
    EXPECT_LT((out - from).cwiseAbs().maxCoeff(), 1e-3f);
}

} // namespace
} // namespace facedrive::aam

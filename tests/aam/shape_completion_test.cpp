// Completing a shape given by its leading vertices (Candide-3's, of a model on a refined mesh): a shape the
// model can express comes back whole, under any similarity; a noisy one is completed by least squares;
// completing allocates nothing once sized; bad sizes are refused.
#include "aam/shape_completion.hpp"
#include "aam/similarity.hpp"
#include "core/error.hpp"
#include "support/allocation_counter.hpp"

#include <Eigen/QR>
#include <gtest/gtest.h>

namespace facedrive::aam
{
namespace
{

ShapeModel small_model()
{
    ShapeModel m;
    std::srand(7);
    m.mean = 40.0f * Eigen::Matrix2Xf::Random(2, 30);
    const Eigen::MatrixXf random = Eigen::MatrixXf::Random(60, 3);
    m.modes = Eigen::HouseholderQR<Eigen::MatrixXf>(random).householderQ() * Eigen::MatrixXf::Identity(60, 3);
    m.variances = Eigen::VectorXf::Constant(3, 25.0f);
    return m;
}

Eigen::Matrix2Xf instance(const ShapeModel& m, const Similarity& pose, const Eigen::Vector3f& p)
{
    Eigen::Matrix2Xf local = m.mean;
    Eigen::Map<Eigen::VectorXf>(local.data(), local.size()) += m.modes * p;
    return pose.apply(local);
}

TEST(ShapeCompletion, AShapeTheModelCanExpressComesBackWhole)
{
    const ShapeModel m = small_model();
    ShapeCompletion completion(m, 22);
    EXPECT_EQ(completion.given(), 22);
    const Eigen::Matrix2Xf full = instance(m, Similarity::from_scale_angle(1.7f, 0.3f, 160, 120), {6, -4, 3});
    Eigen::Matrix2Xf out;
    completion.complete(full.leftCols(22), out);
    ASSERT_EQ(out.cols(), 30);
    EXPECT_LT((out - full).cwiseAbs().maxCoeff(), 1e-2f);
}

TEST(ShapeCompletion, NoisyVerticesAreKeptAndTheOthersFollowTheModel)
{
    const ShapeModel m = small_model();
    ShapeCompletion completion(m, 22);
    const Eigen::Matrix2Xf full = instance(m, Similarity::from_scale_angle(1.0f, 0.0f, 0, 0), {2, 1, -3});
    Eigen::Matrix2Xf given = full.leftCols(22);
    given += 0.5f * Eigen::Matrix2Xf::Random(2, 22);
    Eigen::Matrix2Xf out;
    completion.complete(given, out);
    EXPECT_EQ((out.leftCols(22) - given).norm(), 0.0f);
    EXPECT_LT((out.rightCols(8) - full.rightCols(8)).cwiseAbs().maxCoeff(), 1.5f);
}

TEST(ShapeCompletion, AllocatesNothingOnceSized)
{
    FACEDRIVE_REQUIRE_ALLOCATION_COUNTING();
    const ShapeModel m = small_model();
    ShapeCompletion completion(m, 22);
    const Eigen::Matrix2Xf given = instance(m, Similarity{}, {1, 2, 3}).leftCols(22);
    Eigen::Matrix2Xf out;
    completion.complete(given, out);
    facedrive::testing::AllocationCounter counter;
    completion.complete(given, out);
    EXPECT_EQ(counter.count(), 0u);
}

TEST(ShapeCompletion, BadSizesAreRefused)
{
    const ShapeModel m = small_model();
    EXPECT_THROW(ShapeCompletion(m, 2), Error);
    EXPECT_THROW(ShapeCompletion(m, 31), Error);
    ShapeCompletion completion(m, 22);
    Eigen::Matrix2Xf out;
    EXPECT_THROW(completion.complete(Eigen::Matrix2Xf::Zero(2, 21), out), Error);
}

} // namespace
} // namespace facedrive::aam

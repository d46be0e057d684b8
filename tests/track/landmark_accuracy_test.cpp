// Per-group landmark error: known offsets give known normalised errors, missing points are skipped, bad
// sizes throw.
#include "candide/landmark_scheme.hpp"
#include "core/error.hpp"
#include "track/landmark_accuracy.hpp"

#include <gtest/gtest.h>
#include <limits>

namespace facedrive::track
{
namespace
{

candide::LandmarkScheme four_point_scheme()
{
    candide::LandmarkScheme s;
    s.name = "test4";
    s.landmark_count = 4;
    s.points.assign(4, candide::SurfacePoint::vertex(0));
    s.groups = {{"eyes", 0, 1}, {"mouth", 2, 3}};
    s.normaliser = {0, 1};
    return s;
}

TEST(LandmarkAccuracy, KnownOffsetsGiveKnownErrors)
{
    const candide::LandmarkScheme scheme = four_point_scheme();
    Eigen::Matrix2Xf annotated(2, 4);
    annotated << 0, 100, 30, 70, //
        0, 0, 80, 80;            // eye corners 100 px apart
    Eigen::Matrix2Xf predicted = annotated;
    predicted(0, 2) += 3; // 3% of the eye distance
    predicted(1, 3) -= 4; // 4%
    const LandmarkError e = landmark_error(predicted, annotated, scheme);
    EXPECT_DOUBLE_EQ(e.reference_px, 100);
    EXPECT_EQ(e.points, 4);
    EXPECT_NEAR(e.mean, (0.03 + 0.04) / 4, 1e-6);
    ASSERT_EQ(e.per_group.size(), 2u);
    EXPECT_NEAR(e.per_group[0], 0, 1e-9);
    EXPECT_NEAR(e.per_group[1], 0.035, 1e-6);

    LandmarkErrorSummary sum;
    sum.add(e);
    sum.add(landmark_error(annotated, annotated, scheme));
    const LandmarkErrorSummary mean = sum.averaged();
    EXPECT_EQ(mean.images, 2);
    EXPECT_NEAR(mean.mean, e.mean / 2, 1e-9);
    EXPECT_NEAR(mean.per_group[1], 0.0175, 1e-6);
}

TEST(LandmarkAccuracy, MissingPointsAreSkippedAndBadInputThrows)
{
    const candide::LandmarkScheme scheme = four_point_scheme();
    Eigen::Matrix2Xf annotated(2, 4);
    annotated << 0, 100, 30, 70, 0, 0, 80, 80;
    Eigen::Matrix2Xf predicted = annotated;
    predicted(0, 3) = std::numeric_limits<float>::quiet_NaN();
    predicted(0, 2) += 10;
    const LandmarkError e = landmark_error(predicted, annotated, scheme);
    EXPECT_EQ(e.points, 3);
    EXPECT_EQ(e.group_points[1], 1);
    EXPECT_NEAR(e.per_group[1], 0.1, 1e-6);
    EXPECT_THROW((void)landmark_error(predicted.leftCols(3), annotated, scheme), Error);
    candide::LandmarkScheme no_normaliser = scheme;
    no_normaliser.normaliser = {-1, -1};
    EXPECT_THROW((void)landmark_error(predicted, annotated, no_normaliser), Error);
}

} // namespace
} // namespace facedrive::track

// The rotation FAPs (mpeg4/rotation_faps.hpp): the head's angles round-trip through the matrix in the
// player's order, the signs follow MPEG4_FBA.md, and the order is the one the FAP table's axes give.
#include "mpeg4/rotation_faps.hpp"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace facedrive::mpeg4
{
namespace
{

TEST(RotationFaps, HeadAnglesRoundTripThroughTheMatrix)
{
    for (const Eigen::Vector3d& a : {Eigen::Vector3d(0.3, -0.7, 0.4), Eigen::Vector3d(-0.5, 0.6, -0.5),
                                     Eigen::Vector3d(0, 0.8, 0), Eigen::Vector3d(0.2, 0, -0.3)})
    {
        EXPECT_LT((head_rotation_angles(head_rotation(a)) - a).norm(), 1e-12);
    }
}

TEST(RotationFaps, SignsFollowTheStandard)
{
    // Yaw > 0 turns the gaze (+Z) toward the face's left (+X); pitch > 0 turns it down; roll > 0 tips +Y
    // toward the face's right (-X).
    EXPECT_GT((head_rotation({0, 0.3, 0}) * Eigen::Vector3d::UnitZ()).x(), 0.2);
    EXPECT_LT((head_rotation({0.3, 0, 0}) * Eigen::Vector3d::UnitZ()).y(), -0.2);
    EXPECT_LT((head_rotation({0, 0, 0.3}) * Eigen::Vector3d::UnitY()).x(), -0.2);
    // Both eyeballs' yaw turns the gaze toward +X (the table mirrors nothing for gaze), pitch turns it down.
    EXPECT_GT((fap_rotation(FapId{23}, 0.3) * Eigen::Vector3d::UnitZ()).x(), 0.2);
    EXPECT_GT((fap_rotation(FapId{24}, 0.3) * Eigen::Vector3d::UnitZ()).x(), 0.2);
    EXPECT_LT((fap_rotation(FapId{25}, 0.3) * Eigen::Vector3d::UnitZ()).y(), -0.2);
}

TEST(RotationFaps, HeadIsYawThenPitchThenRoll)
{
    const Eigen::Vector3d a(0.4, -0.6, 0.25);
    const Eigen::Matrix3d expected = (Eigen::AngleAxisd(a.y(), Eigen::Vector3d::UnitY()) *
                                      Eigen::AngleAxisd(a.x(), Eigen::Vector3d::UnitX()) *
                                      Eigen::AngleAxisd(a.z(), Eigen::Vector3d::UnitZ()))
                                         .toRotationMatrix();
    EXPECT_LT((head_rotation(a) - expected).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(RotationFaps, FapsWithoutAnAxisDoNotRotate)
{
    EXPECT_TRUE(fap_rotation(FapId{1}, 0.5).isIdentity());
    EXPECT_TRUE(fap_rotation(FapId{48}, 0.0).isIdentity());
}

} // namespace
} // namespace facedrive::mpeg4

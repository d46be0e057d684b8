// The 2D+3D constraint: a shape that is a projection of Candide-3 stays where it is and its pose is found;
// a vertex pulled off the projection is moved back part of the way; applying it (once per POIC iteration)
// allocates nothing.
#include "aam/shape_constraint_3d.hpp"
#include "candide/model.hpp"
#include "candide/pose.hpp"
#include "core/error.hpp"
#include "support/allocation_counter.hpp"

#include <gtest/gtest.h>

using namespace facedrive;

TEST(Shape3dConstraint, KeepsAProjectionAndPullsAnOutlierBack)
{
    const candide::Model model = candide::load_default_model();
    candide::Pose pose;
    pose.rotation_rad = Eigen::Vector3d(0.1, 0.3, -0.05);
    pose.scale_px = 100;
    pose.translation_px = Eigen::Vector2d(160, 120);
    const Eigen::Matrix3Xd vertices = model.vertices.cast<double>();
    const Eigen::Matrix2Xf projected = candide::project(pose, vertices).cast<float>();

    aam::Shape3dConstraint constraint(model, model.vertex_count());
    Eigen::Matrix2Xf shape = projected;
    constraint.apply(shape);
    EXPECT_LT((shape - projected).cwiseAbs().maxCoeff(), 0.5f);
    EXPECT_NEAR(constraint.last_pose().rotation_rad.y(), 0.3, 0.03);
    EXPECT_NEAR(constraint.last_pose().rotation_rad.x(), 0.1, 0.05);

    // One vertex 12 px off: the 3D face cannot follow it, so the constraint moves it back about halfway.
    const int v = 5;
    shape = projected;
    shape(0, v) += 12;
    constraint.apply(shape);
    const float left = shape(0, v) - projected(0, v);
    EXPECT_GT(left, 3.0f);
    EXPECT_LT(left, 9.0f);
    EXPECT_THROW(aam::Shape3dConstraint(model, 68), Error);
}

TEST(Shape3dConstraint, ApplyAllocatesNothing)
{
    FACEDRIVE_REQUIRE_ALLOCATION_COUNTING();
    const candide::Model model = candide::load_default_model();
    candide::Pose pose;
    pose.scale_px = 90;
    pose.translation_px = Eigen::Vector2d(160, 120);
    const Eigen::Matrix3Xd vertices = model.vertices.cast<double>();
    aam::Shape3dConstraint constraint(model, model.vertex_count());
    Eigen::Matrix2Xf shape = candide::project(pose, vertices).cast<float>();
    constraint.apply(shape);
    std::size_t allocations = 0;
    for (int i = 1; i <= 6; ++i)
    {
        // A turning head, with one vertex off the face each time so the fit has work to do.
        pose.rotation_rad = Eigen::Vector3d(0.03 * i, -0.06 * i, 0.01 * i);
        shape = candide::project(pose, vertices).cast<float>();
        shape(1, 3 * i) += 6;
        facedrive::testing::AllocationCounter counter;
        constraint.apply(shape);
        allocations += counter.count();
        EXPECT_NEAR(constraint.last_pose().rotation_rad.y(), -0.06 * i, 0.03) << "step " << i;
    }
    EXPECT_EQ(allocations, 0u);
}

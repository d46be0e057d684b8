// The 2D+3D constraint: a shape that is a projection of Candide-3 stays where it is and its pose is found;
// a vertex pulled off the projection is moved back part of the way.
#include "aam/shape_constraint_3d.hpp"
#include "candide/model.hpp"
#include "candide/pose.hpp"
#include "core/error.hpp"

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
    EXPECT_NEAR(constraint.last_fit().pose.rotation_rad.y(), 0.3, 0.03);
    EXPECT_NEAR(constraint.last_fit().pose.rotation_rad.x(), 0.1, 0.05);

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

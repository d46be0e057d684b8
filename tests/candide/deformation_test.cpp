// Candide-3 evaluation and projection: the analytic Jacobian wrt pose, shape and animation parameters
// against central finite differences; the dense bases against the sparse units.
#include "candide/deformation.hpp"
#include "candide/model.hpp"

#include <gtest/gtest.h>
#include <random>

namespace facedrive::candide
{
namespace
{

TEST(CandideDeformationIntegration, ShapeMatchesSparseUnits)
{
    const Model model = load_default_model();
    const Deformation d(model);
    Eigen::VectorXd sigma = Eigen::VectorXd::Zero(d.shape_unit_count());
    Eigen::VectorXd alpha = Eigen::VectorXd::Zero(d.animation_unit_count());
    const int jaw = *model.find_animation_unit("AUV11");
    alpha(jaw) = 0.5;
    sigma(0) = -0.3;
    const Eigen::Matrix3Xd g = d.shape_3d(sigma, alpha);
    Eigen::Matrix3Xd expected = model.vertices.cast<double>();
    const Unit& j = model.animation_units[static_cast<std::size_t>(jaw)];
    for (std::size_t r = 0; r < j.vertices.size(); ++r)
    {
        expected.col(j.vertices[r]) += 0.5 * j.displacements.col(static_cast<Eigen::Index>(r)).cast<double>();
    }
    const Unit& s = model.shape_units[0];
    for (std::size_t r = 0; r < s.vertices.size(); ++r)
    {
        expected.col(s.vertices[r]) +=
            -0.3 * s.displacements.col(static_cast<Eigen::Index>(r)).cast<double>();
    }
    EXPECT_LT((g - expected).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(CandideDeformationIntegration, JacobianMatchesFiniteDifferences)
{
    const Model model = load_default_model();
    const Deformation d(model);
    std::vector<SurfacePoint> points = {SurfacePoint::vertex(10), SurfacePoint::vertex(31),
                                        SurfacePoint{{21, 97, 0, 0}, {0.3f, 0.7f, 0, 0}, 2},
                                        SurfacePoint{{67, 68, 71, 72}, {0.25f, 0.25f, 0.25f, 0.25f}, 4}};
    std::vector<int> shape_units = {0, 3, 5, 13};
    std::vector<int> animation_units;
    for (int i = 0; i < 11; ++i)
    {
        animation_units.push_back(i);
    }
    const PointBasis basis = make_point_basis(d, points, shape_units, animation_units);
    const Eigen::Index k = basis.basis.cols();
    const auto n = static_cast<Eigen::Index>(points.size());

    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-0.5, 0.5);
    for (int trial = 0; trial < 5; ++trial)
    {
        Pose pose;
        pose.rotation_rad = Eigen::Vector3d(u(rng), u(rng), u(rng));
        pose.scale_px = 150 + 100 * u(rng);
        pose.translation_px = Eigen::Vector2d(320 + 50 * u(rng), 240 + 50 * u(rng));
        Eigen::VectorXd q(k);
        for (Eigen::Index i = 0; i < k; ++i)
        {
            q(i) = u(rng);
        }
        Eigen::Matrix3Xd mp(3, n);
        Eigen::Matrix2Xd ip(2, n);
        Eigen::MatrixXd jac(2 * n, pose_param_count + k);
        project_with_jacobian(basis, pose, q, mp, ip, jac);

        // The image points agree with the full-model evaluation.
        Eigen::VectorXd sigma = Eigen::VectorXd::Zero(d.shape_unit_count());
        Eigen::VectorXd alpha = Eigen::VectorXd::Zero(d.animation_unit_count());
        for (std::size_t c = 0; c < shape_units.size(); ++c)
        {
            sigma(shape_units[c]) = q(static_cast<Eigen::Index>(c));
        }
        for (std::size_t c = 0; c < animation_units.size(); ++c)
        {
            alpha(animation_units[c]) = q(static_cast<Eigen::Index>(shape_units.size() + c));
        }
        const Eigen::Matrix2Xd full = project(pose, d.shape_3d(sigma, alpha));
        for (Eigen::Index p = 0; p < n; ++p)
        {
            const Eigen::Vector2d expected = points[static_cast<std::size_t>(p)].on(full);
            EXPECT_LT((ip.col(p) - expected).norm(), 1e-9);
        }

        const double h = 1e-6;
        for (Eigen::Index c = 0; c < pose_param_count + k; ++c)
        {
            auto perturbed = [&](double delta)
            {
                Pose pp = pose;
                Eigen::VectorXd qq = q;
                if (c < 3)
                {
                    pp.rotation_rad(c) += delta;
                }
                else if (c == 3)
                {
                    pp.scale_px += delta;
                }
                else if (c < 6)
                {
                    pp.translation_px(c - 4) += delta;
                }
                else
                {
                    qq(c - pose_param_count) += delta;
                }
                Eigen::Matrix3Xd m2(3, n);
                Eigen::Matrix2Xd i2(2, n);
                Eigen::MatrixXd j2(2 * n, pose_param_count + k);
                project_with_jacobian(basis, pp, qq, m2, i2, j2);
                return Eigen::Map<Eigen::VectorXd>(i2.data(), 2 * n).eval();
            };
            const Eigen::VectorXd numeric = (perturbed(h) - perturbed(-h)) / (2 * h);
            const double scale = std::max(1.0, numeric.cwiseAbs().maxCoeff());
            EXPECT_LT((jac.col(c) - numeric).cwiseAbs().maxCoeff() / scale, 1e-5) << "parameter " << c;
        }
    }
}

TEST(CandidePose, ProjectionConventions)
{
    Pose pose;
    pose.scale_px = 100;
    pose.translation_px = Eigen::Vector2d(200, 100);
    // The face's own left (+X) lands on the image's right, model up on image up (smaller y).
    EXPECT_GT(project(pose, Eigen::Vector3d(1, 0, 0)).x(), 200);
    EXPECT_LT(project(pose, Eigen::Vector3d(0, 1, 0)).y(), 100);
    // Positive pitch turns the face down: the nose (+Z) moves down in the image.
    pose.rotation_rad = Eigen::Vector3d(0.3, 0, 0);
    EXPECT_GT(project(pose, Eigen::Vector3d(0, 0, 1)).y(), 100);
    // Positive yaw turns it toward its own left: the nose moves to the image's right.
    pose.rotation_rad = Eigen::Vector3d(0, 0.3, 0);
    EXPECT_GT(project(pose, Eigen::Vector3d(0, 0, 1)).x(), 200);
    // Positive roll tips the top toward -X: the top of the head moves to the image's left.
    pose.rotation_rad = Eigen::Vector3d(0, 0, 0.3);
    EXPECT_LT(project(pose, Eigen::Vector3d(0, 1, 0)).x(), 200);
}

} // namespace
} // namespace facedrive::candide

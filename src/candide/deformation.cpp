#include "candide/deformation.hpp"

#include <cassert>

namespace facedrive::candide
{
namespace
{

Eigen::MatrixXd dense_basis(const std::vector<Unit>& units, int vertex_count)
{
    Eigen::MatrixXd basis = Eigen::MatrixXd::Zero(3 * vertex_count, static_cast<Eigen::Index>(units.size()));
    for (std::size_t u = 0; u < units.size(); ++u)
    {
        const Unit& unit = units[u];
        for (std::size_t r = 0; r < unit.vertices.size(); ++r)
        {
            basis.block<3, 1>(3 * unit.vertices[r], static_cast<Eigen::Index>(u)) +=
                unit.displacements.col(static_cast<Eigen::Index>(r)).cast<double>();
        }
    }
    return basis;
}

} // namespace

Deformation::Deformation(const Model& model)
    : vertex_count_(model.vertex_count()), base_(model.vertices.cast<double>()),
      shape_basis_(dense_basis(model.shape_units, model.vertex_count())),
      animation_basis_(dense_basis(model.animation_units, model.vertex_count()))
{
}

Eigen::Matrix3Xd Deformation::shape_3d(const Eigen::VectorXd& sigma, const Eigen::VectorXd& alpha) const
{
    assert(sigma.size() == shape_basis_.cols() && alpha.size() == animation_basis_.cols());
    Eigen::VectorXd flat = shape_basis_ * sigma + animation_basis_ * alpha;
    Eigen::Matrix3Xd g = base_ + Eigen::Map<const Eigen::Matrix3Xd>(flat.data(), 3, vertex_count_);
    return g;
}

PointBasis make_point_basis(const Deformation& deformation, std::span<const SurfacePoint> points,
                            std::span<const int> shape_units, std::span<const int> animation_units)
{
    PointBasis out;
    const auto n = static_cast<Eigen::Index>(points.size());
    const auto n_shape = static_cast<Eigen::Index>(shape_units.size());
    const auto k = n_shape + static_cast<Eigen::Index>(animation_units.size());
    out.mean = Eigen::Matrix3Xd::Zero(3, n);
    out.basis = Eigen::MatrixXd::Zero(3 * n, k);
    out.shape_units.assign(shape_units.begin(), shape_units.end());
    out.animation_units.assign(animation_units.begin(), animation_units.end());
    for (Eigen::Index p = 0; p < n; ++p)
    {
        const SurfacePoint& sp = points[static_cast<std::size_t>(p)];
        for (int i = 0; i < sp.count; ++i)
        {
            const int v = sp.vertices[static_cast<std::size_t>(i)];
            const double w = sp.weights[static_cast<std::size_t>(i)];
            out.mean.col(p) += w * deformation.base().col(v);
            for (Eigen::Index c = 0; c < n_shape; ++c)
            {
                out.basis.block<3, 1>(3 * p, c) += w * deformation.shape_basis().block<3, 1>(
                                                           3 * v, shape_units[static_cast<std::size_t>(c)]);
            }
            for (Eigen::Index c = n_shape; c < k; ++c)
            {
                out.basis.block<3, 1>(3 * p, c) +=
                    w * deformation.animation_basis().block<3, 1>(
                            3 * v, animation_units[static_cast<std::size_t>(c - n_shape)]);
            }
        }
    }
    return out;
}

void project_with_jacobian(const PointBasis& basis, const Pose& pose, const Eigen::VectorXd& q,
                           Eigen::Matrix3Xd& model_points, Eigen::Matrix2Xd& image_points,
                           Eigen::MatrixXd& jacobian)
{
    const Eigen::Index n = basis.mean.cols();
    const Eigen::Index k = basis.basis.cols();
    assert(q.size() == k && model_points.cols() == n && image_points.cols() == n);
    assert(jacobian.rows() == 2 * n && jacobian.cols() == pose_param_count + k);

    // Model points: mean + B q, written through a flat map (no temporaries).
    Eigen::Map<Eigen::VectorXd> flat(model_points.data(), 3 * n);
    flat.noalias() = basis.basis * q;
    model_points += basis.mean;

    const Eigen::Matrix3d r = rotation_matrix(pose.rotation_rad);
    const double s = pose.scale_px;
    // Rows of P R with P = diag(1, -1) on (x, y): the projection without scale.
    Eigen::Matrix<double, 2, 3> pr;
    pr.row(0) = r.row(0);
    pr.row(1) = -r.row(1);
    Eigen::Matrix<double, 2, 3> pdr[3];
    for (int a = 0; a < 3; ++a)
    {
        const Eigen::Matrix3d dr = rotation_matrix_derivative(pose.rotation_rad, a);
        pdr[a].row(0) = s * dr.row(0);
        pdr[a].row(1) = -s * dr.row(1);
    }
    const Eigen::Matrix<double, 2, 3> spr = s * pr;

    for (Eigen::Index p = 0; p < n; ++p)
    {
        const Eigen::Vector3d x = model_points.col(p);
        const Eigen::Vector2d unscaled = pr * x;
        image_points.col(p) = s * unscaled + pose.translation_px;
        auto rows = jacobian.middleRows<2>(2 * p);
        for (int a = 0; a < 3; ++a)
        {
            rows.col(a) = pdr[a] * x;
        }
        rows.col(3) = unscaled;
        rows.col(4) << 1.0, 0.0;
        rows.col(5) << 0.0, 1.0;
        if (k > 0) // a basis of no columns has no storage: a block of it would offset a null pointer
        {
            rows.rightCols(k).noalias() = spr * basis.basis.middleRows<3>(3 * p);
        }
    }
}

} // namespace facedrive::candide

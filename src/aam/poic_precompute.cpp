#include "aam/poic_precompute.hpp"

#include "core/error.hpp"

#include <Eigen/Cholesky>

namespace facedrive::aam
{

Eigen::Matrix2Xf appearance_gradient(const WarpTable& table, const Eigen::VectorXf& mean)
{
    std::vector<int> index(static_cast<std::size_t>(table.width) * table.height, -1);
    for (int i = 0; i < table.pixel_count(); ++i)
    {
        index[table.pixel[i]] = i;
    }
    auto at = [&](int x, int y) -> int
    {
        if (x < 0 || y < 0 || x >= table.width || y >= table.height)
        {
            return -1;
        }
        return index[static_cast<std::size_t>(y) * table.width + x];
    };
    Eigen::Matrix2Xf gradient(2, table.pixel_count());
    for (int i = 0; i < table.pixel_count(); ++i)
    {
        const int x = table.pixel[i] % table.width;
        const int y = table.pixel[i] / table.width;
        const int offsets[2][2] = {{1, 0}, {0, 1}};
        for (int axis = 0; axis < 2; ++axis)
        {
            const int plus = at(x + offsets[axis][0], y + offsets[axis][1]);
            const int minus = at(x - offsets[axis][0], y - offsets[axis][1]);
            float g = 0;
            if (plus >= 0 && minus >= 0)
            {
                g = 0.5f * (mean(plus) - mean(minus));
            }
            else if (plus >= 0)
            {
                g = mean(plus) - mean(i);
            }
            else if (minus >= 0)
            {
                g = mean(i) - mean(minus);
            }
            gradient(axis, i) = g;
        }
    }
    return gradient;
}

Eigen::MatrixXf combined_basis(const ShapeModel& shape)
{
    Eigen::MatrixXf basis(shape.similarity_basis.rows(), 4 + shape.mode_count());
    basis << shape.similarity_basis, shape.modes;
    return basis;
}

Eigen::MatrixXf warp_jacobian(const WarpTable& table, const Eigen::MatrixXf& basis)
{
    const int m = table.pixel_count();
    Eigen::MatrixXf jacobian(2 * m, basis.cols());
    for (int i = 0; i < m; ++i)
    {
        const Triangle& t = table.triangles[table.triangle[i]];
        const auto& w = table.weights[i];
        for (int axis = 0; axis < 2; ++axis)
        {
            jacobian.row(2 * i + axis) = w[0] * basis.row(2 * t[0] + axis) +
                                         w[1] * basis.row(2 * t[1] + axis) +
                                         w[2] * basis.row(2 * t[2] + axis);
        }
    }
    return jacobian;
}

Eigen::MatrixXf projected_out_basis(const AppearanceModel& appearance)
{
    const Eigen::Index m = appearance.pixel_count();
    Eigen::MatrixXd u(m, appearance.mode_count() + 2);
    u.col(0).setOnes();
    u.col(1) = appearance.mean.cast<double>();
    u.rightCols(appearance.mode_count()) = appearance.modes.cast<double>();
    Eigen::Index kept = 0;
    for (Eigen::Index j = 0; j < u.cols(); ++j)
    {
        Eigen::VectorXd v = u.col(j);
        for (int pass = 0; pass < 2; ++pass)
        {
            v -= u.leftCols(kept) * (u.leftCols(kept).transpose() * v);
        }
        const double norm = v.norm();
        if (norm > 1e-6 * std::sqrt(static_cast<double>(m)))
        {
            u.col(kept++) = v / norm;
        }
    }
    return u.leftCols(kept).cast<float>();
}

RowMajorMatrixXf poic_update_matrix(const ShapeModel& shape, const WarpTable& table,
                                    const AppearanceModel& appearance)
{
    if (appearance.pixel_count() != table.pixel_count())
    {
        throw Error("POIC precompute: appearance model and warp table disagree on the pixel count");
    }
    const Eigen::Matrix2Xf gradient = appearance_gradient(table, appearance.mean);
    const Eigen::MatrixXf jacobian = warp_jacobian(table, combined_basis(shape));
    const int m = table.pixel_count();
    const Eigen::Index n = jacobian.cols();
    Eigen::MatrixXd sd(m, n);
    for (int i = 0; i < m; ++i)
    {
        sd.row(i) =
            (gradient(0, i) * jacobian.row(2 * i) + gradient(1, i) * jacobian.row(2 * i + 1)).cast<double>();
    }
    const Eigen::MatrixXd u = projected_out_basis(appearance).cast<double>();
    sd -= u * (u.transpose() * sd);
    const Eigen::MatrixXd hessian = sd.transpose() * sd;
    const Eigen::LDLT<Eigen::MatrixXd> solver(hessian);
    if (solver.info() != Eigen::Success || !solver.isPositive())
    {
        throw Error(
            "POIC precompute: the Hessian is singular (too few pixels or texture-less mean appearance)");
    }
    return solver.solve(sd.transpose()).cast<float>();
}

} // namespace facedrive::aam

#include "aam/simultaneous_update.hpp"

#include "aam/poic_precompute.hpp"

#include <algorithm>
#include <cmath>

namespace facedrive::aam
{

SimultaneousUpdate::SimultaneousUpdate(const AamLevel& level)
{
    const WarpTable& table = level.warp;
    const AppearanceModel& a = level.appearance;
    const int pixels = table.pixel_count();
    const int modes = a.mode_count();
    gradient_x_.resize(pixels, 1 + modes);
    gradient_y_.resize(pixels, 1 + modes);
    for (int j = 0; j <= modes; ++j)
    {
        const Eigen::Matrix2Xf g =
            appearance_gradient(table, j == 0 ? a.mean : Eigen::VectorXf(a.modes.col(j - 1)));
        gradient_x_.col(j) = g.row(0).transpose();
        gradient_y_.col(j) = g.row(1).transpose();
    }
    const Eigen::MatrixXf jacobian = warp_jacobian(table, combined_basis(level.shape));
    const Eigen::Index n = jacobian.cols();
    jacobian_x_.resize(pixels, n);
    jacobian_y_.resize(pixels, n);
    for (int i = 0; i < pixels; ++i)
    {
        jacobian_x_.row(i) = jacobian.row(2 * i);
        jacobian_y_.row(i) = jacobian.row(2 * i + 1);
    }
    appearance_ = a.modes;
    projected_out_ = projected_out_basis(a);
    coefficients_.resize(1 + modes);
    template_x_.resize(pixels);
    template_y_.resize(pixels);
    weights_.resize(pixels);
    residual_po_.resize(pixels);
    rhs_.resize(n);
    sd_.resize(pixels, n);
    weighted_sd_.resize(pixels, n);
    projection_.resize(projected_out_.cols(), n);
    projection_r_.resize(projected_out_.cols());
    hessian_.resize(n, n);
    solver_ = Eigen::LDLT<Eigen::MatrixXf>(static_cast<Eigen::Index>(n));
}

void SimultaneousUpdate::step(const Eigen::VectorXf& residual, float huber, Eigen::VectorXf& dp)
{
    // Appearance of the current instance: c = A^T r (A0 has unit weight).
    coefficients_(0) = 1;
    coefficients_.tail(coefficients_.size() - 1).noalias() = appearance_.transpose() * residual;
    template_x_.noalias() = gradient_x_ * coefficients_;
    template_y_.noalias() = gradient_y_ * coefficients_;
    sd_ = jacobian_x_.array().colwise() * template_x_.array();
    sd_.array() += jacobian_y_.array().colwise() * template_y_.array();
    projection_.noalias() = projected_out_.transpose() * sd_;
    sd_.noalias() -= projected_out_ * projection_;

    projection_r_.noalias() = projected_out_.transpose() * residual;
    residual_po_ = residual;
    residual_po_.noalias() -= projected_out_ * projection_r_;
    if (huber > 0)
    {
        // Robust sd from the mean absolute residual (1.2533 = sqrt(pi/2) for a Gaussian).
        const float sigma = 1.2533f * residual_po_.cwiseAbs().mean();
        const float k = std::max(huber * sigma, 1e-6f);
        weights_ = (k / residual_po_.cwiseAbs().array().max(1e-12f)).min(1.0f);
        rhs_.noalias() = sd_.transpose() * residual_po_.cwiseProduct(weights_);
        weighted_sd_ = sd_.array().colwise() * weights_.array();
        hessian_.noalias() = sd_.transpose() * weighted_sd_;
    }
    else
    {
        rhs_.noalias() = sd_.transpose() * residual_po_;
        hessian_.noalias() = sd_.transpose() * sd_;
    }
    solver_.compute(hessian_);
    dp = solver_.solve(rhs_);
}

} // namespace facedrive::aam

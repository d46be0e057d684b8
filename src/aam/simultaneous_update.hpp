// The increment of the simultaneous inverse compositional algorithm in its fast, exact project-out form
// (Gross, Matthews & Baker 2005; Tzimiropoulos & Pantic ICCV 2013, "Optimization problems for fast AAM
// fitting in-the-wild", the Fast-SIC / Wiberg solution): the template is the current appearance instance
// A0 + sum c_i A_i (c = A^T r, the residual's projection), so the steepest-descent images
// SD = grad(A0 + sum c_i A_i) . dW/dp are rebuilt per iteration, span{1, A0, A_i} projected out of them,
// and dp = (SD^T SD)^-1 SD^T r: Gauss-Newton for p with c eliminated. Cost O(n m M) per iteration against
// POIC's O(n M), for a Jacobian that follows the face's appearance instead of the mean's.
// Optionally robust: Huber weights (k = 1.345 robust sd of the projected-out residual) per pixel, so
// glasses, hands or specularities pull less (an IRLS step).
// PoicFitter calls it in place of its fixed update matrix when FitOptions::algorithm asks for it.
#pragma once

#include "aam/model.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace facedrive::aam
{

// Per-level constant data (built once per fitter) and scratch (sized once: no allocation per iteration).
class SimultaneousUpdate
{
public:
    SimultaneousUpdate() = default;
    explicit SimultaneousUpdate(const AamLevel& level);

    // dp (4 + k) for the normalised residual r = I(W(x; p)) - A0 over the level's masked pixels.
    // `huber` > 0 weights pixels by Huber's function with k = huber * robust sd.
    void step(const Eigen::VectorXf& residual, float huber, Eigen::VectorXf& dp);

private:
    Eigen::MatrixXf gradient_x_, gradient_y_; // M x (1 + m): d/dx, d/dy of A0 and of every A_i
    Eigen::MatrixXf jacobian_x_, jacobian_y_; // M x n: dW_x/dp, dW_y/dp at p = 0
    Eigen::MatrixXf appearance_;              // M x m eigenfaces
    Eigen::MatrixXf projected_out_;           // M x (m + 2) orthonormal span{1, A0, A_i}
    // scratch
    Eigen::VectorXf coefficients_, template_x_, template_y_, weights_, residual_po_, rhs_;
    Eigen::MatrixXf sd_, weighted_sd_, projection_, hessian_;
    Eigen::VectorXf projection_r_;
    Eigen::LDLT<Eigen::MatrixXf> solver_;
};

} // namespace facedrive::aam

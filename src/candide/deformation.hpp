// Candide-3 evaluation g = g-bar + S sigma + A alpha (Ahlberg 2001, section 3) with dense unit bases, and
// the projected shape's analytic Jacobian with respect to pose, sigma and alpha. `Deformation` is built
// once per model (it precomputes the dense 3N x K bases); queries are const and thread-safe.
#pragma once

#include "candide/model.hpp"
#include "candide/pose.hpp"
#include "candide/surface_point.hpp"

#include <Eigen/Core>
#include <span>
#include <vector>

namespace facedrive::candide
{

class Deformation
{
public:
    // sigma has one entry per model.shape_units, alpha one per model.animation_units (all 65 units; a
    // fit chooses which of them are free).
    explicit Deformation(const Model& model);

    [[nodiscard]] int vertex_count() const noexcept { return vertex_count_; }
    [[nodiscard]] int shape_unit_count() const noexcept { return static_cast<int>(shape_basis_.cols()); }
    [[nodiscard]] int animation_unit_count() const noexcept
    {
        return static_cast<int>(animation_basis_.cols());
    }

    // 3 x N model-frame shape g-bar + S sigma + A alpha.
    [[nodiscard]] Eigen::Matrix3Xd shape_3d(const Eigen::VectorXd& sigma, const Eigen::VectorXd& alpha) const;

    // Row block (3 rows) of the dense bases for one vertex: columns are units.
    [[nodiscard]] const Eigen::MatrixXd& shape_basis() const noexcept { return shape_basis_; } // 3N x nS
    [[nodiscard]] const Eigen::MatrixXd& animation_basis() const noexcept { return animation_basis_; }
    [[nodiscard]] const Eigen::Matrix3Xd& base() const noexcept { return base_; }

private:
    int vertex_count_ = 0;
    Eigen::Matrix3Xd base_;
    Eigen::MatrixXd shape_basis_;     // rows 3v..3v+2 for vertex v
    Eigen::MatrixXd animation_basis_; // rows 3v..3v+2 for vertex v
};

// Precomputed bases restricted to a set of surface points (e.g. the mapped landmarks) and to chosen units,
// for fast repeated evaluation: each point's model position is mean + basis * [sigma_free; alpha_free].
struct PointBasis
{
    Eigen::Matrix3Xd mean; // 3 x P at sigma = alpha = 0
    Eigen::MatrixXd basis; // 3P x K, rows 3p..3p+2 for point p; columns: shape units, then animation units
    std::vector<int> shape_units;     // model.shape_units index per leading column block
    std::vector<int> animation_units; // model.animation_units index per trailing column block
};

[[nodiscard]] PointBasis make_point_basis(const Deformation& deformation,
                                          std::span<const SurfacePoint> points,
                                          std::span<const int> shape_units,
                                          std::span<const int> animation_units);

// Projects the points at parameters q (K = basis.cols()) and fills the Jacobian d(image)/d(pose, q)
// (2P x (6 + K); rows 2p, 2p+1 for point p; pose columns pitch, yaw, roll, scale, tx, ty). `model_points`
// receives the 3 x P model-frame points. Output matrices must be pre-sized; no allocation.
void project_with_jacobian(const PointBasis& basis, const Pose& pose, const Eigen::VectorXd& q,
                           Eigen::Matrix3Xd& model_points, Eigen::Matrix2Xd& image_points,
                           Eigen::MatrixXd& jacobian);

} // namespace facedrive::candide

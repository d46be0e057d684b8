// Quasi-static equilibrium of the tissue model by Projective Dynamics (Bouaziz et al. 2014, ANATOMY.md 2.7,
// 5.3) for springs: the global matrix (N x N over the free points, the same for x, y and z) is assembled and
// factored once (Eigen::SimplicialLDLT); every iteration projects each spring onto its rest length (local
// step) and back-substitutes the residual force for three right-hand sides at once (global step), then
// projects the contact constraints (skin outside the bone, eyelids outside the eyeball, lips in front of the
// teeth). Unconditionally stable for any stiffness; converged when the largest residual force falls below
// the tolerance times that of the load on the undeformed tissue. Loads change only the right-hand side, so
// one factorisation serves every FAP. solve() is const and thread-safe; results do not depend on threads.
#pragma once

#include "anatomy/anatomy_config.hpp"
#include "anatomy/tissue_model.hpp"

#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <memory>

namespace facedrive::anatomy
{

// A rigid jaw pose: x -> rotation * (x - pivot) + pivot + translation.
struct JawPose
{
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
    Eigen::Vector3d pivot = Eigen::Vector3d::Zero();
    Eigen::Vector3d translation = Eigen::Vector3d::Zero();
    [[nodiscard]] Eigen::Vector3d apply(const Eigen::Vector3d& x) const
    {
        return rotation * (x - pivot) + pivot + translation;
    }
    [[nodiscard]] bool is_identity() const { return rotation.isIdentity(0) && translation.isZero(0); }
};

struct Load
{
    Eigen::MatrixX3d forces; // unknown_count x 3 (empty: none)
    JawPose jaw;
};

struct SolveResult
{
    Eigen::MatrixX3d displacement; // unknown_count x 3
    int iterations = 0;
    double residual = 0;       // largest residual force at the end (free directions)
    double residual_limit = 0; // the convergence threshold it was compared with
    bool converged = false;
    int contacts = 0; // constrained points at the end
};

class QuasiStaticSolver
{
public:
    QuasiStaticSolver(const TissueModel& model, const SolverSpec& spec);

    // Equilibrium under `load`, starting from `warm_start` displacements when given (unknown_count x 3).
    [[nodiscard]] SolveResult solve(const Load& load, const Eigen::MatrixX3d* warm_start = nullptr) const;
    // One global step from the undeformed state: the linearised response to the load.
    [[nodiscard]] Eigen::MatrixX3d linear_response(const Load& load) const;

    // Bone-layer position of node i under the jaw pose (neutral when the pose is identity).
    [[nodiscard]] Eigen::Vector3d bone_position(std::size_t node, const JawPose& jaw) const;
    [[nodiscard]] const TissueModel& model() const noexcept { return model_; }

private:
    void residual(const Eigen::Matrix3Xd& points, const Load& load, Eigen::MatrixX3d& r) const;
    void fixed_points(const JawPose& jaw, Eigen::Matrix3Xd& points) const;
    int project(const JawPose& jaw, Eigen::Matrix3Xd& points, Eigen::MatrixX3d& contact_normals) const;

    const TissueModel& model_;
    SolverSpec spec_;
    std::unique_ptr<Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>>> factor_;
};

} // namespace facedrive::anatomy

// Quasi-static equilibrium of the tissue model (ANATOMY.md 2.7, 5.3) by semi-implicit steps: the
// stiffness of the tissue at rest (springs along their axis plus the skin's pre-tension, bone attachment) is
// assembled once as an N x N matrix over the free points (the same for x, y and z) and factored once
// (CHOLMOD). It bounds the Hessian from above, so every step, which solves it against the current residual
// force, lowers the total energy (springs, attachment, contact penalties, minus the work of the muscle
// forces) however stiff the springs; Anderson acceleration over the last steps is taken when it lowers the
// energy further. Contacts (skin outside the bone, eyelids outside the eyeball, lips in front of the teeth)
// are one-sided penalties; when they stay active the solve factors their stiffness in once more. Converged
// when the RMS residual force falls below the tolerance times that of the load on the undeformed tissue.
// Loads change only the right-hand side, so one factorisation serves every FAP. The contacts' factor keeps
// the rest matrix's ordering and symbolic analysis (only the diagonal changes), and a solve can start from
// the contacts an earlier solve of a similar load factored in, so calibrating a
// target's load scale factors its contacts about once rather than once per round
// (SolveResult::contact_factor). Each solve allocates its buffers once (step, Anderson history as a ring of
// columns); an iteration allocates nothing unless it refactors. solve() is const and thread-safe; results do
// not depend on threads.
#pragma once

#include "anatomy/anatomy_config.hpp"
#include "anatomy/detail/sparse_cholesky.hpp"
#include "anatomy/tissue_model.hpp"

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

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
    Eigen::MatrixX3d forces; // TissueModel::unknown_count() x 3 (empty: none)
    JawPose jaw;
};

// The contact penalties' stiffness one solve factored in, for the next solve of a similar load to start from
// (read-only, shared).
struct ContactFactor
{
    Eigen::VectorXd stiffness; // per unknown of the solver that made it
    detail::SparseCholesky factor;
};

struct SolveResult
{
    Eigen::MatrixX3d displacement; // unknown_count x 3
    int iterations = 0;
    double residual = 0;       // RMS residual force at the end (free directions)
    double residual_limit = 0; // the convergence threshold it was compared with
    bool converged = false;
    int contacts = 0;        // active contact penalties at the end
    bool refactored = false; // the contacts' stiffness was factored in (here or by the solve it started from)
    std::shared_ptr<const ContactFactor> contact_factor; // what it factored in (null: the rest matrix served)
};

class QuasiStaticSolver
{
public:
    // region (per skin node, optional): simulate only these nodes' columns, the rest stays at rest (carried
    // by the jaw). Displacements are always indexed by the model's unknowns (zero outside the region).
    QuasiStaticSolver(const TissueModel& model, const SolverSpec& spec,
                      const std::vector<char>* region = nullptr);

    // Equilibrium under `load`, starting from `warm_start` displacements when given (unknown_count x 3), and
    // from the contact stiffness `contact_factor` (a result of this solver's) when given.
    [[nodiscard]] SolveResult
    solve(const Load& load, const Eigen::MatrixX3d* warm_start = nullptr,
          const std::shared_ptr<const ContactFactor>& contact_factor = nullptr) const;
    // One global step from the undeformed state: the linearised response to the load.
    [[nodiscard]] Eigen::MatrixX3d linear_response(const Load& load) const;

    // Bone-layer position of node i under the jaw pose (neutral when the pose is identity).
    [[nodiscard]] Eigen::Vector3d bone_position(std::size_t node, const JawPose& jaw) const;
    [[nodiscard]] const TissueModel& model() const noexcept { return model_; }

private:
    struct Contact
    {
        Eigen::Index unknown = 0;
        double stiffness = 0;
    };
    struct State
    {
        const Eigen::Matrix3Xd* carried = nullptr; // every point at rest, carried by the jaw
        Eigen::Matrix3Xd points;                   // every point, current positions
        Eigen::MatrixX3d gradient;                 // unknown_count x 3: dE/dx
        double energy = 0;
        std::vector<Contact> contacts;
    };

    [[nodiscard]] Eigen::SparseMatrix<double> rest_stiffness() const;
    [[nodiscard]] Eigen::Matrix3Xd carried_rest(const JawPose& jaw) const;
    void place(const Eigen::MatrixX3d& displacement, Eigen::Matrix3Xd& points) const;
    void evaluate(const Load& load, State& state) const;
    void add_contacts(const JawPose& jaw, State& state) const;
    [[nodiscard]] Eigen::MatrixX3d carried_displacement(const Eigen::Matrix3Xd& carried) const;
    [[nodiscard]] Eigen::MatrixX3d to_model(const Eigen::MatrixX3d& local) const;

    // A spring with at least one end in this solver's region, with its ends' unknowns (-1: held at rest).
    struct LocalSpring
    {
        std::uint32_t a = 0, b = 0;
        std::int32_t ua = -1, ub = -1;
        double rest = 0, weight = 0;
    };
    // An intermediate point attached to the bone.
    struct Anchor
    {
        std::uint32_t point = 0;
        std::int32_t unknown = 0;
        double weight = 0;
    };

    const TissueModel& model_;
    SolverSpec spec_;
    std::vector<LocalSpring> springs_;
    std::vector<Anchor> anchors_;
    std::vector<std::int32_t> unknown_of_point_; // this solver's unknowns (a region of the model's)
    std::vector<std::uint32_t> point_of_unknown_;
    Eigen::SparseMatrix<double> stiffness_;    // lower triangle of the rest stiffness (compressed)
    std::vector<Eigen::Index> diagonal_entry_; // per unknown: where its diagonal is in stiffness_'s values
    Eigen::VectorXd point_stiffness_;          // per unknown: mean diagonal of its 3x3 block
    std::unique_ptr<detail::SparseCholesky> factor_;
};

} // namespace facedrive::anatomy

// Semi-implicit quasi-static solver for the spring tissue model.
#include "anatomy/quasi_static_solver.hpp"

#include "core/error.hpp"

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

namespace facedrive::anatomy
{
namespace
{
// Root mean square of the per-point residual forces.
double rms(const Eigen::MatrixX3d& gradient)
{
    return gradient.rows() > 0 ? std::sqrt(gradient.squaredNorm() / static_cast<double>(gradient.rows()))
                               : 0.0;
}
} // namespace

QuasiStaticSolver::QuasiStaticSolver(const TissueModel& model, const SolverSpec& spec,
                                     const std::vector<char>* region)
    : model_(model), spec_(spec)
{
    unknown_of_point_.assign(model.unknown_of_point.size(), -1);
    for (const auto p : model.point_of_unknown)
    {
        if (region == nullptr || (*region)[p % model.node_count] != 0)
        {
            unknown_of_point_[p] = static_cast<std::int32_t>(point_of_unknown_.size());
            point_of_unknown_.push_back(p);
        }
    }
    if (point_of_unknown_.empty())
    {
        throw Error("anatomy: no skin node is near a facial feature point, nothing to simulate");
    }
    for (const auto& spring : model.springs)
    {
        const auto ua = unknown_of_point_[spring.a], ub = unknown_of_point_[spring.b];
        if (ua >= 0 || ub >= 0)
        {
            springs_.push_back(LocalSpring{spring.a, spring.b, ua, ub, spring.rest, spring.weight});
        }
    }
    const auto nodes = static_cast<std::uint32_t>(model.node_count);
    for (std::uint32_t i = 0; i < nodes; ++i)
    {
        const auto u = unknown_of_point_[nodes + i];
        if (u >= 0 && model.anchor_weight[i] > 0)
        {
            anchors_.push_back(Anchor{nodes + i, u, model.anchor_weight[i]});
        }
    }
    stiffness_ = rest_stiffness();
    stiffness_.makeCompressed();
    point_stiffness_ = stiffness_.diagonal();
    diagonal_entry_.resize(point_of_unknown_.size());
    for (Eigen::Index u = 0; u < stiffness_.outerSize(); ++u)
    {
        // Columns are sorted, and the lower triangle's column u starts at its diagonal.
        const Eigen::Index entry = stiffness_.outerIndexPtr()[u];
        assert(stiffness_.innerIndexPtr()[entry] == u);
        diagonal_entry_[static_cast<std::size_t>(u)] = entry;
    }
    factor_ = std::make_unique<detail::SparseCholesky>(stiffness_);
}

Eigen::SparseMatrix<double> QuasiStaticSolver::rest_stiffness() const
{
    // w (1 + tension) I per spring bounds the spring's Hessian w (a a^T + tension I + (1 - L/|d|)(I - a a^T))
    // from above for any stretch, so a full step never raises the energy (as in Projective Dynamics), and
    // the matrix is the same for x, y and z.
    const auto& m = model_;
    const auto nu = static_cast<Eigen::Index>(point_of_unknown_.size());
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(springs_.size() + static_cast<std::size_t>(nu));
    Eigen::VectorXd diagonal = Eigen::VectorXd::Zero(nu);
    for (const auto& s : springs_)
    {
        const double w = s.weight * (1.0 + m.tension);
        const auto ua = s.ua, ub = s.ub;
        if (ua >= 0)
        {
            diagonal[ua] += w;
        }
        if (ub >= 0)
        {
            diagonal[ub] += w;
        }
        if (ua >= 0 && ub >= 0)
        {
            t.emplace_back(std::max(ua, ub), std::min(ua, ub), -w);
        }
    }
    for (const auto& anchor : anchors_)
    {
        diagonal[anchor.unknown] += anchor.weight;
    }
    for (Eigen::Index u = 0; u < nu; ++u)
    {
        t.emplace_back(u, u, diagonal[u]);
    }
    Eigen::SparseMatrix<double> k(nu, nu);
    k.setFromTriplets(t.begin(), t.end());
    return k;
}

Eigen::Vector3d QuasiStaticSolver::bone_position(std::size_t node, const JawPose& jaw) const
{
    const auto n = static_cast<Eigen::Index>(model_.node_count);
    const Eigen::Vector3d b = model_.points.col(2 * n + static_cast<Eigen::Index>(node));
    const double w = model_.jaw_weight[static_cast<Eigen::Index>(node)];
    return w > 0 ? Eigen::Vector3d(b + w * (jaw.apply(b) - b)) : b;
}

Eigen::MatrixX3d QuasiStaticSolver::to_model(const Eigen::MatrixX3d& local) const
{
    Eigen::MatrixX3d out = Eigen::MatrixX3d::Zero(static_cast<Eigen::Index>(model_.unknown_count()), 3);
    for (std::size_t u = 0; u < point_of_unknown_.size(); ++u)
    {
        out.row(model_.unknown_of_point[point_of_unknown_[u]]) = local.row(static_cast<Eigen::Index>(u));
    }
    return out;
}

Eigen::MatrixX3d QuasiStaticSolver::carried_displacement(const Eigen::Matrix3Xd& carried) const
{
    Eigen::MatrixX3d d(static_cast<Eigen::Index>(point_of_unknown_.size()), 3);
    for (std::size_t u = 0; u < point_of_unknown_.size(); ++u)
    {
        const auto p = point_of_unknown_[u];
        d.row(static_cast<Eigen::Index>(u)) = (carried.col(p) - model_.points.col(p)).transpose();
    }
    return d;
}

void QuasiStaticSolver::place(const Eigen::MatrixX3d& displacement, Eigen::Matrix3Xd& points) const
{
    const auto nu = static_cast<Eigen::Index>(point_of_unknown_.size());
    for (Eigen::Index u = 0; u < nu; ++u)
    {
        const auto p = point_of_unknown_[static_cast<std::size_t>(u)];
        points.col(p) = model_.points.col(p) + displacement.row(u).transpose();
    }
}

Eigen::Matrix3Xd QuasiStaticSolver::carried_rest(const JawPose& jaw) const
{
    Eigen::Matrix3Xd carried = model_.points;
    if (jaw.is_identity())
    {
        return carried;
    }
    const auto n = static_cast<Eigen::Index>(model_.node_count);
    for (Eigen::Index p = 0; p < carried.cols(); ++p)
    {
        const double w = model_.jaw_weight[p % n];
        if (w > 0)
        {
            const Eigen::Vector3d rest = carried.col(p);
            carried.col(p) = rest + w * (jaw.apply(rest) - rest);
        }
    }
    return carried;
}

void QuasiStaticSolver::evaluate(const Load& load, State& state) const
{
    const auto& m = model_;
    const auto nu = static_cast<Eigen::Index>(point_of_unknown_.size());
    const Eigen::Matrix3Xd& x = state.points;
    Eigen::MatrixX3d& g = state.gradient;
    g.setZero(nu, 3);
    double energy = 0;
    for (const auto& anchor : anchors_)
    {
        // The anchor: the neutral intermediate point carried by the skull / jaw.
        const Eigen::Vector3d d = x.col(anchor.point) - state.carried->col(anchor.point);
        energy += 0.5 * anchor.weight * d.squaredNorm();
        g.row(anchor.unknown) += anchor.weight * d.transpose();
    }
    for (const auto& s : springs_)
    {
        const Eigen::Vector3d d = x.col(s.a) - x.col(s.b);
        // Pre-tension acts in the frame the bone carries the skin in: a rigid jaw rotation costs nothing.
        const Eigen::Vector3d shift = d - (state.carried->col(s.a) - state.carried->col(s.b));
        const double len = d.norm();
        const double stretch = len - s.rest;
        energy += 0.5 * s.weight * (stretch * stretch + m.tension * shift.squaredNorm());
        Eigen::Vector3d grad = s.weight * m.tension * shift;
        if (len > 1e-300)
        {
            grad += s.weight * (stretch / len) * d;
        }
        if (s.ua >= 0)
        {
            g.row(s.ua) += grad.transpose();
        }
        if (s.ub >= 0)
        {
            g.row(s.ub) -= grad.transpose();
        }
    }
    if (load.forces.rows() == static_cast<Eigen::Index>(m.unknown_count()))
    {
        // Loads are indexed by the model's unknowns.
        for (Eigen::Index u = 0; u < nu; ++u)
        {
            const auto p = point_of_unknown_[static_cast<std::size_t>(u)];
            const Eigen::RowVector3d f = load.forces.row(m.unknown_of_point[p]);
            energy -= f.dot((x.col(p) - m.points.col(p)).transpose());
            g.row(u) -= f;
        }
    }
    state.energy = energy;
    add_contacts(load.jaw, state);
}

void QuasiStaticSolver::add_contacts(const JawPose& jaw, State& state) const
{
    const auto& m = model_;
    const auto n = static_cast<Eigen::Index>(m.node_count);
    const Eigen::Matrix3Xd& x = state.points;
    state.contacts.clear();
    // A one-sided quadratic penalty on `shortfall` = required - actual gap along `normal`.
    auto penalise = [&](Eigen::Index point, const Eigen::Vector3d& normal, double shortfall)
    {
        const auto u = unknown_of_point_[static_cast<std::size_t>(point)];
        const double k = spec_.contact_stiffness * point_stiffness_[u];
        state.energy += 0.5 * k * shortfall * shortfall;
        state.gradient.row(u) -= k * shortfall * normal.transpose();
        state.contacts.push_back(Contact{u, k});
    };
    const bool moved = !jaw.is_identity();
    for (std::size_t u = 0; u < point_of_unknown_.size(); ++u)
    {
        const Eigen::Index p = point_of_unknown_[u];
        const bool surface = p < n;
        const Eigen::Index i = surface ? p : p - n;
        Eigen::Vector3d normal = m.normals.col(i);
        const double w = m.jaw_weight[i];
        if (moved && w > 0)
        {
            normal = (normal + w * (jaw.rotation * normal - normal)).normalized();
        }
        const Eigen::Vector3d bone = bone_position(static_cast<std::size_t>(i), jaw);
        const double gap = (x.col(p) - bone).dot(normal);
        const double min_gap = m.thickness[i] * (surface ? m.skull_gap_surface : m.skull_gap_intermediate);
        if (gap < min_gap)
        {
            penalise(p, normal, min_gap - gap);
        }
    }
    for (std::size_t k = 0; k < m.eyeball_nodes.size(); ++k)
    {
        const Eyeball& e = m.eyeball_side[k] == 0 ? m.left_eye : m.right_eye;
        const Eigen::Index i = m.eyeball_nodes[k];
        if (unknown_of_point_[static_cast<std::size_t>(i)] < 0)
        {
            continue;
        }
        const double min_distance = m.eyeball_min_distance * (m.points.col(i) - e.centre).norm();
        const Eigen::Vector3d d = x.col(i) - e.centre;
        const double len = d.norm();
        if (len < min_distance && len > 0)
        {
            penalise(i, d / len, min_distance - len);
        }
    }
    for (const auto& c : m.teeth_contacts)
    {
        if (unknown_of_point_[c.node] < 0)
        {
            continue;
        }
        const Eigen::Vector3d t = c.lower ? jaw.apply(c.teeth_point) : c.teeth_point;
        const Eigen::Vector3d normal = c.lower ? Eigen::Vector3d(jaw.rotation * c.normal) : c.normal;
        const double offset = (x.col(c.node) - t).dot(normal);
        if (offset < c.min_offset)
        {
            penalise(c.node, normal, c.min_offset - offset);
        }
    }
}

Eigen::MatrixX3d QuasiStaticSolver::linear_response(const Load& load) const
{
    const Eigen::Matrix3Xd carried = carried_rest(load.jaw);
    State state;
    state.carried = &carried;
    state.points = carried;
    evaluate(load, state);
    return to_model(carried_displacement(carried) + factor_->solve(-state.gradient));
}

SolveResult QuasiStaticSolver::solve(const Load& load, const Eigen::MatrixX3d* warm_start,
                                     const std::shared_ptr<const ContactFactor>& contact_factor) const
{
    const auto nu = static_cast<Eigen::Index>(point_of_unknown_.size());
    SolveResult result;
    const Eigen::Matrix3Xd carried = carried_rest(load.jaw);
    State state;
    state.carried = &carried;
    state.points = carried; // what is not simulated stays where the bone carries it
    evaluate(load, state);
    const double initial = rms(state.gradient);
    result.residual_limit = spec_.residual_tolerance * initial;
    result.displacement = carried_displacement(carried);
    if (warm_start != nullptr && warm_start->rows() == static_cast<Eigen::Index>(model_.unknown_count()) &&
        warm_start->allFinite())
    {
        Eigen::MatrixX3d start(nu, 3);
        for (Eigen::Index u = 0; u < nu; ++u)
        {
            start.row(u) =
                warm_start->row(model_.unknown_of_point[point_of_unknown_[static_cast<std::size_t>(u)]]);
        }
        State warm = state;
        place(start, warm.points);
        evaluate(load, warm);
        if (warm.energy < state.energy)
        {
            state = std::move(warm);
            result.displacement = start;
        }
    }
    // The contact penalties' stiffness is not in the rest matrix: once contacts persist, it is factored in
    // (isotropically, so the matrix still bounds the Hessian and full steps still lower the energy). A
    // larger diagonal keeps that bound, so the contacts an earlier solve factored in are a safe start.
    const detail::SparseCholesky* factor = factor_.get();
    std::shared_ptr<const ContactFactor> with_contacts;
    Eigen::VectorXd covered = Eigen::VectorXd::Zero(nu); // contact stiffness in the factor or the update
    if (contact_factor != nullptr && contact_factor->stiffness.size() == nu)
    {
        with_contacts = contact_factor;
        factor = &with_contacts->factor;
        covered = with_contacts->stiffness;
        result.refactored = true;
    }
    // Contacts that arrive a few at a time (most do) are added to the factor's matrix A as a low-rank
    // update, by the Woodbury identity: (A + U D U^T)^-1 = A^-1 - W S^-1 W^T, W = A^-1 U,
    // S = D^-1 + U^T W, where U's columns are the contact unknowns' unit vectors and D their stiffness. That
    // costs one factor solve per three contacts instead of a factorisation; past `update_limit` contacts
    // the factorisation is the cheaper one.
    const Eigen::Index update_limit = std::clamp<Eigen::Index>(
        static_cast<Eigen::Index>(factor_->refactor_cost_in_solves()) * 3 / 2, 0, 96);
    std::vector<Eigen::Index> update_unknowns;
    std::vector<double> update_stiffness;
    Eigen::MatrixXd update_w;      // nu x k: A^-1 U
    Eigen::MatrixX3d unit_columns; // right-hand sides for W, three contacts at a time
    Eigen::MatrixX3d unit_solution;
    Eigen::MatrixXd update_capacitance;
    Eigen::LDLT<Eigen::MatrixXd> update_ldlt;
    Eigen::MatrixX3d update_rhs, update_z;
    std::vector<double> work;
    Eigen::SparseMatrix<double> contact_matrix; // the rest matrix plus the contacts, made on first need
    auto refactor = [&](const State& at)
    {
        const auto first_new = static_cast<Eigen::Index>(update_unknowns.size());
        for (const auto& c : at.contacts)
        {
            if (covered[c.unknown] < c.stiffness)
            {
                update_unknowns.push_back(c.unknown);
                update_stiffness.push_back(c.stiffness - covered[c.unknown]);
                covered[c.unknown] = c.stiffness;
            }
        }
        const auto k = static_cast<Eigen::Index>(update_unknowns.size());
        if (k == first_new)
        {
            return false;
        }
        result.refactored = true;
        if (k > update_limit)
        {
            if (contact_matrix.nonZeros() == 0)
            {
                contact_matrix = stiffness_;
            }
            for (Eigen::Index u = 0; u < nu; ++u)
            {
                const auto entry = diagonal_entry_[static_cast<std::size_t>(u)];
                contact_matrix.valuePtr()[entry] = stiffness_.valuePtr()[entry] + covered[u];
            }
            with_contacts = std::make_shared<const ContactFactor>(
                ContactFactor{covered, factor_->refactored(contact_matrix)});
            factor = &with_contacts->factor;
            update_unknowns.clear();
            update_stiffness.clear();
            update_w.resize(nu, 0);
            return true;
        }
        update_w.conservativeResize(nu, k);
        unit_columns.setZero(nu, 3);
        for (Eigen::Index j = first_new; j < k; j += 3)
        {
            const Eigen::Index m = std::min<Eigen::Index>(3, k - j);
            for (Eigen::Index c = 0; c < m; ++c)
            {
                unit_columns(update_unknowns[static_cast<std::size_t>(j + c)], c) = 1;
            }
            factor->solve(unit_columns, unit_solution, work);
            update_w.middleCols(j, m) = unit_solution.leftCols(m);
            for (Eigen::Index c = 0; c < m; ++c)
            {
                unit_columns(update_unknowns[static_cast<std::size_t>(j + c)], c) = 0;
            }
        }
        update_capacitance.resize(k, k);
        for (Eigen::Index i = 0; i < k; ++i)
        {
            for (Eigen::Index j = 0; j <= i; ++j)
            {
                // W's rows at the contact unknowns: A^-1 is symmetric, so S is too.
                const double v = 0.5 * (update_w(update_unknowns[static_cast<std::size_t>(i)], j) +
                                        update_w(update_unknowns[static_cast<std::size_t>(j)], i));
                update_capacitance(i, j) = update_capacitance(j, i) = v;
            }
            update_capacitance(i, i) += 1.0 / update_stiffness[static_cast<std::size_t>(i)];
        }
        update_ldlt.compute(update_capacitance);
        return true;
    };
    // One step: solves the factored matrix (with the low-rank contact update) against the residual force.
    Eigen::MatrixX3d step(nu, 3), negative_gradient(nu, 3);
    auto solve_step = [&]
    {
        negative_gradient = -state.gradient;
        factor->solve(negative_gradient, step, work);
        const auto k = static_cast<Eigen::Index>(update_unknowns.size());
        if (k > 0)
        {
            update_rhs.resize(k, 3);
            for (Eigen::Index i = 0; i < k; ++i)
            {
                update_rhs.row(i) = step.row(update_unknowns[static_cast<std::size_t>(i)]);
            }
            update_z = update_ldlt.solve(update_rhs);
            step.noalias() -= update_w * update_z;
        }
    };

    // Anderson acceleration (type II, Peng et al. 2018) of the fixed-point map x -> x + step(x), safeguarded
    // by the energy: the accelerated point is taken only when it is lower than the plain step's. The last
    // `window` differences of steps (f) and iterates (g) are kept as a ring of columns.
    constexpr int window = 5;
    const Eigen::Index dim = nu * 3;
    Eigen::MatrixXd d_f(dim, window), d_g(dim, window);
    int history = 0, oldest = 0; // columns in use; the oldest one's index
    auto clear_history = [&] { history = oldest = 0; };
    bool have_prev = false;
    Eigen::VectorXd f_prev(dim), g_prev(dim), candidate(dim);
    Eigen::MatrixX3d next(nu, 3);
    Eigen::MatrixXd normal(window, window);
    Eigen::VectorXd rhs(window), gamma(window);
    Eigen::LDLT<Eigen::MatrixXd> normal_ldlt(window);
    State plain, accelerated;
    plain.carried = accelerated.carried = &carried;
    for (int it = 0;; ++it)
    {
        result.residual = rms(state.gradient);
        result.iterations = it;
        result.contacts = static_cast<int>(state.contacts.size());
        if (!std::isfinite(result.residual))
        {
            throw Error("anatomy: the tissue solver diverged (non-finite residual)");
        }
        if (result.residual <= result.residual_limit || !(initial > 0))
        {
            result.converged = true;
            break;
        }
        if (it == spec_.max_iterations)
        {
            break;
        }
        if (!state.contacts.empty() && it >= spec_.contact_refactor_after && refactor(state))
        {
            clear_history();
            have_prev = false;
        }
        solve_step();
        next = result.displacement + step;
        plain.points = state.points;
        place(next, plain.points);
        evaluate(load, plain);
        if (!(plain.energy <= state.energy))
        {
            // The step ran into contacts the matrix does not know yet: factor them in, and halve the step if
            // that is not enough.
            if (refactor(plain))
            {
                clear_history();
                have_prev = false;
                solve_step();
            }
            for (int halving = 0; halving < 30; ++halving, step *= 0.5)
            {
                next = result.displacement + step;
                plain.points = state.points;
                place(next, plain.points);
                evaluate(load, plain);
                if (plain.energy <= state.energy)
                {
                    break;
                }
            }
        }

        const Eigen::Map<const Eigen::VectorXd> g(next.data(), dim);
        const Eigen::Map<const Eigen::VectorXd> f(step.data(), dim);
        if (have_prev)
        {
            const int column = history < window ? history++ : std::exchange(oldest, (oldest + 1) % window);
            d_f.col(column) = f - f_prev;
            d_g.col(column) = g - g_prev;
        }
        f_prev = f;
        g_prev = g;
        have_prev = true;
        bool took_accelerated = false;
        if (history > 0)
        {
            // Oldest first, as the history was once kept, so that the sums run in the same order.
            auto column = [&](Eigen::Index a) { return (oldest + a) % window; };
            const Eigen::Index k = history;
            for (Eigen::Index a = 0; a < k; ++a)
            {
                rhs[a] = d_f.col(column(a)).dot(f);
                for (Eigen::Index b = 0; b <= a; ++b)
                {
                    normal(a, b) = normal(b, a) = d_f.col(column(a)).dot(d_f.col(column(b)));
                }
            }
            auto used = normal.topLeftCorner(k, k);
            used.diagonal().array() += 1e-10 * used.diagonal().maxCoeff() + 1e-300;
            normal_ldlt.compute(used);
            gamma.head(k) = normal_ldlt.solve(rhs.head(k));
            if (gamma.head(k).allFinite())
            {
                candidate = g;
                for (Eigen::Index a = 0; a < k; ++a)
                {
                    candidate -= gamma[a] * d_g.col(column(a));
                }
                const Eigen::Map<const Eigen::MatrixX3d> x(candidate.data(), nu, 3);
                accelerated.points = state.points;
                place(x, accelerated.points);
                evaluate(load, accelerated);
                if (accelerated.energy < plain.energy)
                {
                    result.displacement = x;
                    std::swap(state, accelerated);
                    took_accelerated = true;
                }
            }
        }
        if (!took_accelerated)
        {
            if (!(plain.energy <= state.energy))
            {
                break; // no decrease left at floating-point precision
            }
            // The history stays: the plain step is as much a sample of the fixed-point map as an accelerated
            // one, and clearing it here kept the acceleration from ever starting.
            result.displacement = next;
            std::swap(state, plain);
        }
    }
    result.contact_factor = with_contacts;
    result.displacement = to_model(result.displacement);
    return result;
}

} // namespace facedrive::anatomy

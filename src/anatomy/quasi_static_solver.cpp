// Projective-Dynamics quasi-static solver for the spring tissue model.
#include "anatomy/quasi_static_solver.hpp"

#include "core/error.hpp"

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace facedrive::anatomy
{

QuasiStaticSolver::QuasiStaticSolver(const TissueModel& model, const SolverSpec& spec)
    : model_(model), spec_(spec),
      factor_(std::make_unique<Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>>>())
{
    const auto n = static_cast<Eigen::Index>(model.unknown_count());
    if (n == 0)
    {
        throw Error("anatomy: no skin node is near a facial feature point, nothing to simulate");
    }
    std::vector<Eigen::Triplet<double>> triplets;
    triplets.reserve(model.springs.size() * 4);
    Eigen::VectorXd diagonal = Eigen::VectorXd::Zero(n);
    for (const auto& s : model.springs)
    {
        const auto ua = model.unknown_of_point[s.a], ub = model.unknown_of_point[s.b];
        if (ua >= 0)
        {
            diagonal[ua] += s.weight;
        }
        if (ub >= 0)
        {
            diagonal[ub] += s.weight;
        }
        if (ua >= 0 && ub >= 0)
        {
            triplets.emplace_back(ua, ub, -s.weight);
            triplets.emplace_back(ub, ua, -s.weight);
        }
    }
    const auto nodes = static_cast<Eigen::Index>(model.node_count);
    for (Eigen::Index i = 0; i < nodes; ++i)
    {
        const auto u = model.unknown_of_point[static_cast<std::size_t>(nodes + i)];
        if (u >= 0)
        {
            diagonal[u] += model.anchor_weight[i];
        }
    }
    const double regulariser = 1e-10 * diagonal.maxCoeff();
    for (Eigen::Index i = 0; i < n; ++i)
    {
        triplets.emplace_back(i, i, diagonal[i] + regulariser);
    }
    Eigen::SparseMatrix<double> a(n, n);
    a.setFromTriplets(triplets.begin(), triplets.end());
    factor_->compute(a);
    if (factor_->info() != Eigen::Success)
    {
        throw Error(
            "anatomy: the tissue system is not positive definite (a skin region without attachment?)");
    }
}

Eigen::Vector3d QuasiStaticSolver::bone_position(std::size_t node, const JawPose& jaw) const
{
    const auto n = static_cast<Eigen::Index>(model_.node_count);
    const Eigen::Vector3d b = model_.points.col(2 * n + static_cast<Eigen::Index>(node));
    const double w = model_.jaw_weight[static_cast<Eigen::Index>(node)];
    return w > 0 ? Eigen::Vector3d(b + w * (jaw.apply(b) - b)) : b;
}

void QuasiStaticSolver::fixed_points(const JawPose& jaw, Eigen::Matrix3Xd& points) const
{
    points = model_.points;
    if (jaw.is_identity())
    {
        return;
    }
    const auto n = static_cast<Eigen::Index>(model_.node_count);
    for (Eigen::Index i = 0; i < n; ++i)
    {
        if (model_.jaw_weight[i] > 0)
        {
            points.col(2 * n + i) = bone_position(static_cast<std::size_t>(i), jaw);
        }
    }
}

void QuasiStaticSolver::residual(const Eigen::Matrix3Xd& points, const Load& load, Eigen::MatrixX3d& r) const
{
    if (load.forces.rows() == static_cast<Eigen::Index>(model_.unknown_count()))
    {
        r = load.forces;
    }
    else
    {
        r.setZero(static_cast<Eigen::Index>(model_.unknown_count()), 3);
    }
    const auto n = static_cast<Eigen::Index>(model_.node_count);
    const bool moved = !load.jaw.is_identity();
    for (Eigen::Index i = 0; i < n; ++i)
    {
        const auto u = model_.unknown_of_point[static_cast<std::size_t>(n + i)];
        if (u >= 0 && model_.anchor_weight[i] > 0)
        {
            // The anchor: the neutral intermediate point carried by the skull / jaw.
            const Eigen::Vector3d rest = model_.points.col(n + i);
            const double w = model_.jaw_weight[i];
            const Eigen::Vector3d anchor =
                (moved && w > 0) ? Eigen::Vector3d(rest + w * (load.jaw.apply(rest) - rest)) : rest;
            r.row(u) += model_.anchor_weight[i] * (anchor - points.col(n + i)).transpose();
        }
    }
    for (const auto& s : model_.springs)
    {
        const Eigen::Vector3d d = points.col(s.a) - points.col(s.b);
        const double len = d.norm();
        // Gradient of w/2 (|d| - L)^2: w (d - L d/|d|), the PD projection's residual.
        const Eigen::Vector3d g =
            len > 1e-300 ? Eigen::Vector3d(s.weight * (1.0 - s.rest / len) * d) : Eigen::Vector3d::Zero();
        const auto ua = model_.unknown_of_point[s.a], ub = model_.unknown_of_point[s.b];
        if (ua >= 0)
        {
            r.row(ua) -= g.transpose();
        }
        if (ub >= 0)
        {
            r.row(ub) += g.transpose();
        }
    }
}

int QuasiStaticSolver::project(const JawPose& jaw, Eigen::Matrix3Xd& points, Eigen::MatrixX3d& contact) const
{
    const auto& m = model_;
    const auto n = static_cast<Eigen::Index>(m.node_count);
    contact.setZero(static_cast<Eigen::Index>(m.unknown_count()), 3);
    int count = 0;
    auto push = [&](Eigen::Index point, const Eigen::Vector3d& normal, double amount)
    {
        points.col(point) += amount * normal;
        contact.row(m.unknown_of_point[static_cast<std::size_t>(point)]) = normal.transpose();
        ++count;
    };
    const bool moved = !jaw.is_identity();
    for (std::size_t u = 0; u < m.unknown_count(); ++u)
    {
        const Eigen::Index p = m.point_of_unknown[u];
        const bool surface = p < n;
        const Eigen::Index i = surface ? p : p - n;
        Eigen::Vector3d normal = m.normals.col(i);
        const double w = m.jaw_weight[i];
        if (moved && w > 0)
        {
            normal = (normal + w * (jaw.rotation * normal - normal)).normalized();
        }
        const Eigen::Vector3d bone = bone_position(static_cast<std::size_t>(i), jaw);
        const double gap = (points.col(p) - bone).dot(normal);
        const double min_gap = m.thickness[i] * (surface ? m.skull_gap_surface : m.skull_gap_intermediate);
        if (gap < min_gap)
        {
            push(p, normal, min_gap - gap);
        }
    }
    for (std::size_t k = 0; k < m.eyeball_nodes.size(); ++k)
    {
        const Eyeball& e = m.eyeball_side[k] == 0 ? m.left_eye : m.right_eye;
        const Eigen::Index i = m.eyeball_nodes[k];
        const double min_distance = m.eyeball_min_distance * (m.points.col(i) - e.centre).norm();
        const Eigen::Vector3d d = points.col(i) - e.centre;
        const double len = d.norm();
        if (len < min_distance && len > 0)
        {
            push(i, d / len, min_distance - len);
        }
    }
    for (const auto& c : m.teeth_contacts)
    {
        const Eigen::Vector3d t = c.lower ? jaw.apply(c.teeth_point) : c.teeth_point;
        const Eigen::Vector3d normal = c.lower ? Eigen::Vector3d(jaw.rotation * c.normal) : c.normal;
        const double offset = (points.col(c.node) - t).dot(normal);
        if (offset < c.min_offset)
        {
            push(c.node, normal, c.min_offset - offset);
        }
    }
    return count;
}

Eigen::MatrixX3d QuasiStaticSolver::linear_response(const Load& load) const
{
    Eigen::Matrix3Xd points;
    fixed_points(load.jaw, points);
    Eigen::MatrixX3d r;
    residual(points, load, r);
    return factor_->solve(r);
}

SolveResult QuasiStaticSolver::solve(const Load& load, const Eigen::MatrixX3d* warm_start) const
{
    const auto& m = model_;
    const auto nu = static_cast<Eigen::Index>(m.unknown_count());
    SolveResult result;
    Eigen::Matrix3Xd points;
    fixed_points(load.jaw, points);
    Eigen::MatrixX3d r;
    residual(points, load, r);
    const double initial = r.rowwise().norm().maxCoeff();
    result.residual_limit = spec_.residual_tolerance * initial;
    result.displacement.setZero(nu, 3);
    auto write = [&]()
    {
        for (Eigen::Index u = 0; u < nu; ++u)
        {
            const auto p = m.point_of_unknown[static_cast<std::size_t>(u)];
            points.col(p) = m.points.col(p) + result.displacement.row(u).transpose();
        }
    };
    Eigen::MatrixX3d contact = Eigen::MatrixX3d::Zero(nu, 3);
    auto step_constraints = [&]()
    {
        result.contacts = project(load.jaw, points, contact);
        for (Eigen::Index u = 0; u < nu; ++u)
        {
            const auto p = m.point_of_unknown[static_cast<std::size_t>(u)];
            result.displacement.row(u) = (points.col(p) - m.points.col(p)).transpose();
        }
    };
    if (warm_start != nullptr && warm_start->rows() == nu)
    {
        result.displacement = *warm_start;
        write();
        step_constraints();
    }
    if (!(initial > 0))
    {
        result.converged = true;
        return result;
    }
    // Anderson acceleration (type II, window m) of the projected PD fixed-point map g(u); reset when the
    // residual grows, so the plain PD step is the fallback.
    constexpr int window = 6;
    const Eigen::Index dim = nu * 3;
    std::vector<Eigen::VectorXd> d_f, d_g;
    Eigen::VectorXd f_prev, g_prev;
    double best = std::numeric_limits<double>::infinity();
    for (int it = 0; it <= spec_.max_iterations; ++it)
    {
        residual(points, load, r);
        for (Eigen::Index u = 0; u < nu; ++u)
        {
            const Eigen::RowVector3d c = contact.row(u);
            if (!c.isZero())
            {
                const double into = r.row(u).dot(c);
                if (into < 0)
                {
                    r.row(u) -= into * c; // the contact's reaction force
                }
            }
        }
        result.residual = r.rowwise().norm().maxCoeff();
        result.iterations = it;
        if (!std::isfinite(result.residual))
        {
            throw Error("anatomy: the tissue solver diverged (non-finite residual)");
        }
        if (result.residual <= result.residual_limit)
        {
            result.converged = true;
            break;
        }
        if (it == spec_.max_iterations)
        {
            break;
        }
        if (result.residual > 4 * best)
        {
            d_f.clear();
            d_g.clear();
            f_prev.resize(0);
        }
        best = std::min(best, result.residual);
        const Eigen::MatrixX3d current = result.displacement;
        result.displacement += factor_->solve(r);
        write();
        step_constraints();
        const Eigen::VectorXd g = Eigen::Map<const Eigen::VectorXd>(result.displacement.data(), dim);
        const Eigen::VectorXd f = g - Eigen::Map<const Eigen::VectorXd>(current.data(), dim);
        if (f_prev.size() == dim)
        {
            d_f.push_back(f - f_prev);
            d_g.push_back(g - g_prev);
            if (static_cast<int>(d_f.size()) > window)
            {
                d_f.erase(d_f.begin());
                d_g.erase(d_g.begin());
            }
        }
        f_prev = f;
        g_prev = g;
        if (!d_f.empty())
        {
            const auto k = static_cast<Eigen::Index>(d_f.size());
            Eigen::MatrixXd normal(k, k);
            Eigen::VectorXd rhs(k);
            for (Eigen::Index a = 0; a < k; ++a)
            {
                rhs[a] = d_f[static_cast<std::size_t>(a)].dot(f);
                for (Eigen::Index b = 0; b <= a; ++b)
                {
                    normal(a, b) = normal(b, a) =
                        d_f[static_cast<std::size_t>(a)].dot(d_f[static_cast<std::size_t>(b)]);
                }
            }
            normal.diagonal().array() += 1e-10 * normal.diagonal().maxCoeff() + 1e-300;
            const Eigen::VectorXd gamma = normal.ldlt().solve(rhs);
            if (gamma.allFinite())
            {
                Eigen::VectorXd next = g;
                for (Eigen::Index a = 0; a < k; ++a)
                {
                    next -= gamma[a] * d_g[static_cast<std::size_t>(a)];
                }
                result.displacement = Eigen::Map<const Eigen::MatrixX3d>(next.data(), nu, 3);
                write();
                step_constraints();
            }
        }
    }
    return result;
}

} // namespace facedrive::anatomy

// Per-FAP calibration of muscle activations / jaw pose and assembly of the vertex displacements.
#include "anatomy/synthesis.hpp"

#include "afm/face_model.hpp"
#include "anatomy/detail/point_grid.hpp"
#include "anatomy/quasi_static_solver.hpp"
#include "core/error.hpp"
#include "mpeg4/fap_frame.hpp"
#include "mpeg4/fap_table.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <mutex>
#include <thread>

namespace facedrive::anatomy
{
namespace
{
// Non-negative least squares for a few columns by enumerating active sets (k <= 4).
Eigen::VectorXd nnls(const Eigen::MatrixXd& d, const Eigen::Vector3d& target)
{
    const auto k = d.cols();
    Eigen::VectorXd best = Eigen::VectorXd::Zero(k);
    double best_err = target.squaredNorm();
    for (int mask = 1; mask < (1 << k); ++mask)
    {
        std::vector<Eigen::Index> cols;
        for (Eigen::Index c = 0; c < k; ++c)
        {
            if ((mask >> c) & 1)
            {
                cols.push_back(c);
            }
        }
        Eigen::MatrixXd sub(3, static_cast<Eigen::Index>(cols.size()));
        for (std::size_t c = 0; c < cols.size(); ++c)
        {
            sub.col(static_cast<Eigen::Index>(c)) = d.col(cols[c]);
        }
        // Small ridge term keeps nearly parallel responses from cancelling each other.
        const Eigen::MatrixXd normal =
            sub.transpose() * sub +
            1e-6 * sub.squaredNorm() * Eigen::MatrixXd::Identity(sub.cols(), sub.cols());
        const Eigen::VectorXd a = normal.ldlt().solve(sub.transpose() * target);
        if ((a.array() < 0).any())
        {
            continue;
        }
        const double err = (sub * a - target).squaredNorm() + 1e-9 * a.squaredNorm();
        if (err < best_err)
        {
            best_err = err;
            best.setZero();
            for (std::size_t c = 0; c < cols.size(); ++c)
            {
                best[cols[c]] = a[static_cast<Eigen::Index>(c)];
            }
        }
    }
    return best;
}

struct Context
{
    const AnatomyInput& in;
    const AnatomyConfig& config;
    const TissueModel& tissue;
    const std::vector<Muscle>& muscles;
    const QuasiStaticSolver& solver;
    std::vector<std::int32_t> follower_driver; // per vertex: node (>= 0), -2 jaw-rigid, -3 static, -1 n/a
    std::vector<char> jaw_rigid;               // per vertex: lower teeth / tongue

    [[nodiscard]] const Muscle* muscle(const std::string& name) const
    {
        for (const auto& m : muscles)
        {
            if (m.name == name)
            {
                return &m;
            }
        }
        return nullptr;
    }

    [[nodiscard]] Eigen::MatrixX3d forces(const std::vector<const Muscle*>& group) const
    {
        const auto n = static_cast<Eigen::Index>(tissue.node_count);
        const double share = config.tissue.muscle_surface_share;
        Eigen::MatrixX3d f = Eigen::MatrixX3d::Zero(static_cast<Eigen::Index>(tissue.unknown_count()), 3);
        for (const Muscle* m : group)
        {
            for (std::size_t k = 0; k < m->nodes.size(); ++k)
            {
                const Eigen::Index node = m->nodes[k];
                const auto us = tissue.unknown_of_point[static_cast<std::size_t>(node)];
                const auto um = tissue.unknown_of_point[static_cast<std::size_t>(n + node)];
                const Eigen::RowVector3d force = m->force.col(static_cast<Eigen::Index>(k)).transpose();
                if (us >= 0)
                {
                    f.row(us) += share * force;
                }
                if (um >= 0)
                {
                    f.row(um) += (1.0 - share) * force;
                }
            }
        }
        return f;
    }

    // Jaw opening after Posselt's envelope of motion: rotation about the condylar axis, and a glide of the
    // condyles forward and down the articular eminence that grows with the opening (tissue_layers.json
    // jaw.glide): a hinge for small openings, so the incisal point and the chin move down and back, with the
    // glide taking over in wide ones. The rotation's sign depends on the head's axis; the glide does not.
    [[nodiscard]] JawPose jaw_rotation(double angle) const
    {
        const TissueSpec& spec = config.tissue;
        JawPose pose;
        pose.pivot = 0.5 * (tissue.condyle_left + tissue.condyle_right);
        const Eigen::Vector3d axis = (tissue.condyle_left - tissue.condyle_right).normalized();
        pose.rotation = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
        const double a = std::abs(angle);
        const double glide = spec.jaw_glide_es0_per_rad * tissue.es0 * a * a / (a + spec.jaw_glide_onset_rad);
        const double slope = spec.jaw_eminence_slope_rad;
        pose.translation = glide * Eigen::Vector3d(0, -std::sin(slope), std::cos(slope));
        return pose;
    }

    // Vertex displacements from a surface solution (or none) plus jaw / eye rigid parts.
    [[nodiscard]] Eigen::Matrix3Xd vertex_deltas(const Eigen::MatrixX3d* displacement, const JawPose& jaw,
                                                 const std::vector<std::uint32_t>* eye,
                                                 const Eigen::Matrix3Xd* eye_delta) const
    {
        const auto v_count = in.positions.cols();
        Eigen::Matrix3Xd node_delta = Eigen::Matrix3Xd::Zero(3, static_cast<Eigen::Index>(tissue.node_count));
        if (displacement != nullptr)
        {
            for (std::size_t i = 0; i < tissue.node_count; ++i)
            {
                const auto u = tissue.unknown_of_point[i];
                if (u >= 0)
                {
                    node_delta.col(static_cast<Eigen::Index>(i)) = displacement->row(u).transpose();
                }
            }
        }
        Eigen::Matrix3Xd out = Eigen::Matrix3Xd::Zero(3, v_count);
        const bool jaw_moves = !jaw.is_identity();
        for (Eigen::Index v = 0; v < v_count; ++v)
        {
            const auto node = tissue.vertex_node[static_cast<std::size_t>(v)];
            if (node != TissueModel::no_node)
            {
                out.col(v) = node_delta.col(node);
            }
            else if (jaw_rigid[static_cast<std::size_t>(v)] != 0)
            {
                out.col(v) = jaw_moves ? Eigen::Vector3d(jaw.apply(in.positions.col(v)) - in.positions.col(v))
                                       : Eigen::Vector3d::Zero();
            }
            else
            {
                const auto d = follower_driver[static_cast<std::size_t>(v)];
                if (d >= 0)
                {
                    out.col(v) = node_delta.col(d);
                }
                else if (d == -2 && jaw_moves)
                {
                    out.col(v) = jaw.apply(in.positions.col(v)) - in.positions.col(v);
                }
            }
        }
        if (eye != nullptr && eye_delta != nullptr)
        {
            for (std::size_t k = 0; k < eye->size(); ++k)
            {
                out.col((*eye)[k]) = eye_delta->col(static_cast<Eigen::Index>(k));
            }
        }
        return out;
    }
};

// Followers: every vertex in no set follows its nearest skin node, or the jaw / skull when a lower / upper
// tooth is nearer; eyelashes follow the skin only.
void assign_followers(Context& c)
{
    const auto& in = c.in;
    const auto v_count = static_cast<std::size_t>(in.positions.cols());
    c.follower_driver.assign(v_count, -1);
    c.jaw_rigid.assign(v_count, 0);
    std::vector<char> owned(v_count, 0);
    for (const auto* set :
         {&in.skin, &in.upper_teeth, &in.lower_teeth, &in.tongue, &in.left_eyeball, &in.right_eyeball})
    {
        for (const auto v : *set)
        {
            owned[v] = 1;
        }
    }
    for (const auto* set : {&in.lower_teeth, &in.tongue})
    {
        for (const auto v : *set)
        {
            c.jaw_rigid[v] = 1;
        }
    }
    const auto n = static_cast<Eigen::Index>(c.tissue.node_count);
    const Eigen::Matrix3Xd surface = c.tissue.points.leftCols(n);
    const double cell = std::max(c.tissue.mean_edge * 2, 1e-9);
    const detail::PointGrid skin_grid(surface, {}, cell);
    std::vector<std::uint32_t> lower = in.lower_teeth, upper = in.upper_teeth;
    lower.insert(lower.end(), in.tongue.begin(), in.tongue.end());
    const detail::PointGrid lower_grid(in.positions, lower, cell);
    const detail::PointGrid upper_grid(in.positions, upper, cell);
    std::vector<char> lash(v_count, 0);
    for (const auto v : in.eyelashes)
    {
        lash[v] = 1;
    }
    for (std::size_t v = 0; v < v_count; ++v)
    {
        if (owned[v] != 0)
        {
            continue;
        }
        const Eigen::Vector3d p = in.positions.col(static_cast<Eigen::Index>(v));
        const auto s = skin_grid.nearest(p);
        double best = (surface.col(s) - p).squaredNorm();
        c.follower_driver[v] = static_cast<std::int32_t>(s);
        if (lash[v] != 0)
        {
            continue;
        }
        if (!lower.empty())
        {
            const auto t = lower_grid.nearest(p);
            const double d = (in.positions.col(t) - p).squaredNorm();
            if (d < best)
            {
                best = d;
                c.follower_driver[v] = -2;
            }
        }
        if (!upper.empty())
        {
            const auto t = upper_grid.nearest(p);
            if ((in.positions.col(t) - p).squaredNorm() < best)
            {
                c.follower_driver[v] = -3;
            }
        }
    }
}

Eigen::Vector3d node_displacement(const TissueModel& tissue, const Eigen::MatrixX3d& displacement,
                                  std::uint32_t node)
{
    const auto u = tissue.unknown_of_point[node];
    return u >= 0 ? Eigen::Vector3d(displacement.row(u).transpose()) : Eigen::Vector3d::Zero();
}

// Secant iteration on the load scale s until the feature point reaches the reference value.
struct Calibrated
{
    SolveResult solution;
    double scale = 0;
    double value = 0;
    int iterations = 0;
};

Calibrated calibrate(const Context& c, const QuasiStaticSolver& solver, const mpeg4::FapId id,
                     double reference, std::uint32_t node, double s0,
                     const std::function<Load(double)>& load_at)
{
    const auto& solver_spec = c.config.tissue.solver;
    const mpeg4::FapuSet& fapu = c.tissue.fapu;
    Calibrated out;
    double s = s0, prev_s = 0, prev_v = 0;
    bool have_prev = false;
    Eigen::MatrixX3d warm;
    double warm_scale = 0;
    // The rounds' loads differ only in scale, so the contacts one round factored in serve the next.
    std::shared_ptr<const ContactFactor> contacts;
    for (int round = 0; round < std::max(1, solver_spec.calibration_rounds); ++round)
    {
        Eigen::MatrixX3d start;
        if (warm_scale != 0)
        {
            start = warm * (s / warm_scale);
        }
        SolveResult r = solver.solve(load_at(s), warm_scale != 0 ? &start : nullptr, contacts);
        contacts = r.contact_factor;
        out.iterations += r.iterations;
        const double v =
            mpeg4::fap_value_from_displacement(id, node_displacement(c.tissue, r.displacement, node), fapu);
        // Keep the round closest to the reference (the secant can overshoot on contact nonlinearity).
        if (round == 0 || std::abs(v - reference) < std::abs(out.value - reference))
        {
            out.solution = r;
            out.scale = s;
            out.value = v;
        }
        warm = r.displacement;
        warm_scale = s;
        if (std::abs(v - reference) <= solver_spec.calibration_tolerance * std::abs(reference))
        {
            break;
        }
        double next = 0;
        if (have_prev && std::abs(v - prev_v) > 1e-12 * std::abs(reference))
        {
            next = s + (reference - v) * (s - prev_s) / (v - prev_v);
        }
        else if (std::abs(v) > 1e-12 * std::abs(reference) && v * reference > 0)
        {
            next = s * reference / v;
        }
        if (!(next > 0) || !std::isfinite(next))
        {
            next = s * 2; // wrong side: push harder
        }
        prev_s = s;
        prev_v = v;
        have_prev = true;
        s = std::min(next, s * 8);
    }
    return out;
}

// Skin nodes within `margin_es0` of a node the muscles pull on, or of the feature point.
std::vector<char> muscle_region(const TissueModel& tissue, const std::vector<const Muscle*>& muscles,
                                std::uint32_t feature_node, double margin_es0)
{
    const auto n = static_cast<Eigen::Index>(tissue.node_count);
    const Eigen::Matrix3Xd surface = tissue.points.leftCols(n);
    std::vector<std::uint32_t> seeds{feature_node};
    for (const Muscle* m : muscles)
    {
        seeds.insert(seeds.end(), m->nodes.begin(), m->nodes.end());
    }
    std::sort(seeds.begin(), seeds.end());
    seeds.erase(std::unique(seeds.begin(), seeds.end()), seeds.end());
    const double margin = margin_es0 * tissue.es0;
    // A node is in when a seed is within the margin: one bounded query per node over a grid of the seeds,
    // rather than listing (and sorting) every seed's neighbourhood, which overlap by the thousands.
    const detail::PointGrid seed_grid(surface, std::move(seeds), std::max(margin, tissue.mean_edge * 2));
    std::vector<char> region(tissue.node_count, 0);
    for (Eigen::Index i = 0; i < n; ++i)
    {
        region[static_cast<std::size_t>(i)] = seed_grid.any_within(surface.col(i), margin) ? 1 : 0;
    }
    return region;
}

SynthesisedTarget synthesise_one(const Context& c, const FapTargetSpec& spec, std::string& skip_reason)
{
    const mpeg4::FapId id{spec.fap};
    const mpeg4::FapInfo& info = mpeg4::fap_info(id);
    SynthesisedTarget target;
    target.fap = spec.fap;
    target.reference_value = spec.reference_value;
    TargetReport& report = target.report;
    report.fap = spec.fap;
    report.name = afm::target_name(spec.fap, spec.reference_value);
    report.reference_value = spec.reference_value;
    const mpeg4::FapuSet& fapu = c.tissue.fapu;
    const Eigen::Vector3d goal = mpeg4::fap_displacement(id, spec.reference_value, fapu);

    if (spec.kind == GeneratorKind::EyeThrust || spec.kind == GeneratorKind::Pupil)
    {
        const bool left = info.feature_point == "3.5";
        const auto& vertices = left ? c.in.left_eyeball : c.in.right_eyeball;
        const Eyeball& eye = left ? c.tissue.left_eye : c.tissue.right_eye;
        if (!eye.present)
        {
            skip_reason = "the head has no " + std::string(left ? "left" : "right") + " eyeball";
            return target;
        }
        Eigen::Matrix3Xd eye_delta = Eigen::Matrix3Xd::Zero(3, static_cast<Eigen::Index>(vertices.size()));
        if (spec.kind == GeneratorKind::EyeThrust)
        {
            report.generator = "eyeball translation";
            eye_delta.colwise() = goal;
            report.achieved_value = spec.reference_value;
        }
        else
        {
            // Pupil dilation: the front cap of the eyeball, radially about the gaze axis (+Z): the pupil rim
            // (IRISD0/6 from the axis in the neutral face) moves by half the diameter change, the iris rim
            // (IRISD0/2) stays.
            report.generator = "pupil dilation";
            const double r_pupil = fapu.irisd0 / 6.0, r_iris = fapu.irisd0 / 2.0;
            const double grow = 0.5 * spec.reference_value * fapu.unit_size(mpeg4::FapuKind::IRISD);
            for (std::size_t k = 0; k < vertices.size(); ++k)
            {
                const Eigen::Vector3d d = c.in.positions.col(vertices[k]) - eye.centre;
                const double rho = std::hypot(d.x(), d.y());
                if (d.z() <= 0 || rho >= r_iris || rho <= 1e-12)
                {
                    continue;
                }
                const double t = rho <= r_pupil ? rho / r_pupil : (r_iris - rho) / (r_iris - r_pupil);
                eye_delta.col(static_cast<Eigen::Index>(k)) =
                    Eigen::Vector3d(d.x(), d.y(), 0) / rho * (grow * t);
            }
            report.achieved_value = spec.reference_value;
        }
        target.deltas = c.vertex_deltas(nullptr, JawPose{}, &vertices, &eye_delta);
        return target;
    }

    const auto fdp = c.tissue.fdp_node.find(std::string(info.feature_point));
    if (fdp == c.tissue.fdp_node.end())
    {
        skip_reason = "the head has no feature point " + std::string(info.feature_point);
        return target;
    }
    const std::uint32_t node = fdp->second;
    if (c.tissue.unknown_of_point[node] < 0)
    {
        skip_reason = "feature point " + std::string(info.feature_point) + " is not on simulated skin";
        return target;
    }

    Calibrated cal;
    JawPose final_jaw;
    if (spec.kind == GeneratorKind::JawRotation || spec.kind == GeneratorKind::JawTranslation)
    {
        const bool rotation = spec.kind == GeneratorKind::JawRotation;
        report.generator = rotation ? "jaw rotation" : "jaw translation";
        auto load_at = [&](double s)
        {
            Load load;
            if (rotation)
            {
                load.jaw = c.jaw_rotation(0.05 * s);
            }
            else
            {
                load.jaw.translation = goal * s;
            }
            return load;
        };
        // Linearised first guess of the scale.
        const Eigen::MatrixX3d lin = c.solver.linear_response(load_at(1.0));
        const double v1 =
            mpeg4::fap_value_from_displacement(id, node_displacement(c.tissue, lin, node), fapu);
        double s0 = (std::abs(v1) > 1e-9 && v1 * spec.reference_value > 0) ? spec.reference_value / v1 : 1.0;
        if (rotation && !(v1 * spec.reference_value > 0))
        {
            s0 = -1.0; // the axis points the other way on this head
        }
        if (s0 < 0)
        {
            // Negative scales: calibrate on |s| with the sign folded into the load.
            auto flipped = [&](double s) { return load_at(-s); };
            cal = calibrate(c, c.solver, id, spec.reference_value, node, -s0, flipped);
            final_jaw = flipped(cal.scale).jaw;
            cal.scale = -cal.scale;
        }
        else
        {
            cal = calibrate(c, c.solver, id, spec.reference_value, node, s0, load_at);
            final_jaw = load_at(cal.scale).jaw;
        }
        report.activations.emplace_back(rotation ? "angle_rad" : "shift",
                                        rotation ? 0.05 * cal.scale : cal.scale);
    }
    else
    {
        report.generator = "muscles";
        std::vector<std::vector<const Muscle*>> groups;
        std::vector<std::string> names;
        for (const auto& name : spec.muscles)
        {
            if (const Muscle* m = c.muscle(name))
            {
                if (spec.tied && !groups.empty())
                {
                    groups.front().push_back(m);
                    names.front() += "+" + name;
                }
                else
                {
                    groups.push_back({m});
                    names.push_back(name);
                }
            }
        }
        if (groups.empty())
        {
            skip_reason = "none of its muscles could be placed on this head";
            return target;
        }
        // Muscles act locally: simulate the skin within reach of their force fields and the feature point,
        // which makes each solve a fraction of the whole face.
        std::vector<const Muscle*> used;
        for (const auto& g : groups)
        {
            used.insert(used.end(), g.begin(), g.end());
        }
        const std::vector<char> region =
            muscle_region(c.tissue, used, node, c.config.tissue.solver.region_margin_es0);
        const QuasiStaticSolver solver(c.tissue, c.config.tissue.solver, &region);
        std::vector<Eigen::MatrixX3d> fields;
        Eigen::MatrixXd response(3, static_cast<Eigen::Index>(groups.size()));
        for (std::size_t g = 0; g < groups.size(); ++g)
        {
            fields.push_back(c.forces(groups[g]));
            Load load;
            load.forces = fields.back();
            response.col(static_cast<Eigen::Index>(g)) =
                node_displacement(c.tissue, solver.linear_response(load), node);
        }
        const Eigen::VectorXd a = nnls(response, goal);
        if (!(a.sum() > 0))
        {
            skip_reason = "its muscles cannot move feature point " + std::string(info.feature_point) +
                          " in the FAP's direction";
            return target;
        }
        Eigen::MatrixX3d base = Eigen::MatrixX3d::Zero(fields.front().rows(), 3);
        for (std::size_t g = 0; g < fields.size(); ++g)
        {
            base += a[static_cast<Eigen::Index>(g)] * fields[g];
        }
        auto load_at = [&](double s)
        {
            Load load;
            load.forces = base * s;
            return load;
        };
        cal = calibrate(c, solver, id, spec.reference_value, node, 1.0, load_at);
        for (std::size_t g = 0; g < groups.size(); ++g)
        {
            report.activations.emplace_back(names[g], a[static_cast<Eigen::Index>(g)] * cal.scale);
            if (a[static_cast<Eigen::Index>(g)] > 0)
            {
                for (const Muscle* m : groups[g])
                {
                    const double k = muscle_contraction(
                        *m, node_displacement(c.tissue, cal.solution.displacement, m->insertion_node));
                    report.contraction = std::max(report.contraction, k);
                    if (k > m->max_contraction && report.warning.empty())
                    {
                        report.warning = m->name + " contracts " + std::to_string(k) + ", beyond its range " +
                                         std::to_string(m->max_contraction);
                    }
                }
            }
        }
    }
    const Eigen::Vector3d d = node_displacement(c.tissue, cal.solution.displacement, node);
    report.achieved_value = cal.value;
    const Eigen::Vector3d dir = info.direction.normalized();
    report.off_axis = d.norm() > 0 ? (d - d.dot(dir) * dir).norm() / d.norm() : 0.0;
    report.iterations = cal.iterations;
    report.residual = cal.solution.residual;
    report.residual_limit = cal.solution.residual_limit;
    report.converged = cal.solution.converged;
    if (std::abs(cal.value - spec.reference_value) > 0.05 * std::abs(spec.reference_value) &&
        report.warning.empty())
    {
        report.warning =
            "reached " + std::to_string(cal.value) + " of " + std::to_string(spec.reference_value);
    }
    target.deltas = c.vertex_deltas(&cal.solution.displacement, final_jaw, nullptr, nullptr);
    return target;
}
} // namespace

Synthesis synthesise_targets(const AnatomyInput& input, const AnatomyConfig& config,
                             const SynthesisOptions& options)
{
    Synthesis out;
    report_progress(options.progress, "tissue model", 0, 3);
    out.tissue = build_tissue_model(input, config.tissue);
    report_progress(options.progress, "tissue model", 1, 3);
    std::vector<std::string> skipped_muscles;
    out.muscles = build_muscles(out.tissue, config.muscles, &skipped_muscles);
    report_progress(options.progress, "factorisation", 2, 3);
    const QuasiStaticSolver solver(out.tissue, config.tissue.solver);
    report_progress(options.progress, "factorisation", 3, 3);
    Context context{input, config, out.tissue, out.muscles, solver, {}, {}};
    assign_followers(context);

    std::vector<const FapTargetSpec*> todo;
    for (const auto& t : config.targets)
    {
        if (options.faps.empty() ||
            std::find(options.faps.begin(), options.faps.end(), t.fap) != options.faps.end())
        {
            todo.push_back(&t);
        }
    }
    std::vector<SynthesisedTarget> results(todo.size());
    std::vector<std::string> reasons(todo.size());
    std::vector<std::string> errors(todo.size());
    const int threads = std::max(1, options.threads > 0 ? options.threads : config.tissue.solver.threads);
    std::mutex progress_mutex;
    std::size_t done = 0;
    // Each thread takes the next target not yet taken: targets are independent and each is computed the
    // same way wherever it runs, so results never depend on scheduling, and no thread idles while another
    // still has a queue of slow lip targets.
    std::atomic<std::size_t> next{0};
    auto work = [&]
    {
        for (std::size_t k = next++; k < todo.size(); k = next++)
        {
            try
            {
                results[k] = synthesise_one(context, *todo[k], reasons[k]);
                // No facial motion moves a vertex by more than the pupil distance: larger means divergence.
                if (reasons[k].empty() && (!results[k].deltas.allFinite() ||
                                           results[k].deltas.cwiseAbs().maxCoeff() > out.tissue.es0))
                {
                    errors[k] = "displacements beyond ES0 or not finite (the tissue solver diverged)";
                }
            }
            catch (const std::exception& e)
            {
                errors[k] = e.what();
            }
            const std::lock_guard lock(progress_mutex);
            report_progress(options.progress, "morph targets", ++done, todo.size());
        }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t)
    {
        pool.emplace_back(work);
    }
    work();
    for (auto& t : pool)
    {
        t.join();
    }
    for (std::size_t k = 0; k < todo.size(); ++k)
    {
        const std::string name = afm::target_name(todo[k]->fap, todo[k]->reference_value);
        if (!errors[k].empty())
        {
            // One target failing (e.g. the solver diverging) must not lose the others: it is left out and
            // reported like a FAP the head cannot show.
            out.skipped.push_back("FAP " + std::to_string(todo[k]->fap) + " " + name +
                                  ": failed: " + errors[k]);
            continue;
        }
        if (!reasons[k].empty())
        {
            out.skipped.push_back("FAP " + std::to_string(todo[k]->fap) + " " + name + ": " + reasons[k]);
        }
        else
        {
            out.targets.push_back(std::move(results[k]));
        }
    }
    for (const auto& m : skipped_muscles)
    {
        out.skipped.push_back("muscle " + m + ": its feature points are missing");
    }
    return out;
}

} // namespace facedrive::anatomy

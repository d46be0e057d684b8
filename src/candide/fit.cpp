#include "candide/fit.hpp"

#include "core/error.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>

namespace facedrive::candide
{
namespace
{

std::vector<int> resolve_units(const std::vector<Unit>& units, const std::vector<std::string>& names,
                               bool animation, const char* kind)
{
    std::vector<int> out;
    if (names.empty())
    {
        for (std::size_t i = 0; i < units.size(); ++i)
        {
            if (!animation || units[i].label.starts_with("AUV"))
            {
                out.push_back(static_cast<int>(i));
            }
        }
        return out;
    }
    for (const auto& name : names)
    {
        bool found = false;
        for (std::size_t i = 0; i < units.size() && !found; ++i)
        {
            if (units[i].name == name || (!units[i].label.empty() && units[i].label == name))
            {
                out.push_back(static_cast<int>(i));
                found = true;
            }
        }
        if (!found)
        {
            throw Error(std::string("fit: no ") + kind + " unit named '" + name + "' in the Candide model");
        }
    }
    return out;
}

} // namespace

struct LandmarkFitter::Impl
{
    Deformation deformation;
    const Model* model = nullptr;
    FitOptions options;
    int landmark_count = 0;
    std::vector<int> landmark_of_point; // scheme landmark index per fitted point
    std::vector<double> scheme_weight;  // per fitted point
    PointBasis basis;
    Eigen::VectorXd fixed_shape;     // shape parameters when they are not fitted
    Eigen::VectorXd prior_precision; // per parameter (pose entries 0 except a weak pitch/yaw prior)

    // Workspace, sized once.
    Eigen::Matrix3Xd model_points;
    Eigen::Matrix2Xd image_points;
    Eigen::Matrix2Xd target;
    Eigen::VectorXd point_weight; // 0 for missing landmarks
    Eigen::MatrixXd jacobian, weighted_jacobian, hessian, damped;
    Eigen::VectorXd gradient, step, q, q_trial, residual;
    Eigen::LDLT<Eigen::MatrixXd> solver;

    Impl(const Model& m, const LandmarkScheme& scheme, const FitOptions& o)
        : deformation(m), model(&m), options(o)
    {
        landmark_count = scheme.landmark_count;
        std::vector<SurfacePoint> points;
        for (int i = 0; i < scheme.landmark_count; ++i)
        {
            const auto& p = scheme.points[static_cast<std::size_t>(i)];
            if (p)
            {
                for (int k = 0; k < p->count; ++k)
                {
                    if (p->vertices[static_cast<std::size_t>(k)] >= m.vertex_count())
                    {
                        throw Error("fit: scheme '" + scheme.name + "' landmark " + std::to_string(i) +
                                    " uses a vertex the model does not have");
                    }
                }
                points.push_back(*p);
                landmark_of_point.push_back(i);
                scheme_weight.push_back(scheme.weights.empty() ? 1.0
                                                               : scheme.weights[static_cast<std::size_t>(i)]);
            }
        }
        const auto shape_units = options.fit_shape
                                     ? resolve_units(m.shape_units, options.shape_units, false, "shape")
                                     : std::vector<int>{};
        const auto animation_units =
            options.fit_animation
                ? resolve_units(m.animation_units, options.animation_units, true, "animation")
                : std::vector<int>{};
        basis = make_point_basis(deformation, points, shape_units, animation_units);
        fixed_shape = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(m.shape_units.size()));
        if (!options.fit_shape && options.fixed_shape_params.size() > 0)
        {
            if (options.fixed_shape_params.size() != fixed_shape.size())
            {
                throw Error("fit: fixed_shape_params has " +
                            std::to_string(options.fixed_shape_params.size()) + " entries, the model has " +
                            std::to_string(fixed_shape.size()) + " shape units");
            }
            fixed_shape = options.fixed_shape_params;
            std::vector<int> all_shape_units(static_cast<std::size_t>(fixed_shape.size()));
            for (std::size_t i = 0; i < all_shape_units.size(); ++i)
            {
                all_shape_units[i] = static_cast<int>(i);
            }
            const PointBasis shape_only = make_point_basis(deformation, points, all_shape_units, {});
            const Eigen::VectorXd offset = shape_only.basis * fixed_shape;
            basis.mean += Eigen::Map<const Eigen::Matrix3Xd>(offset.data(), 3, basis.mean.cols());
        }

        const auto n = static_cast<Eigen::Index>(points.size());
        const Eigen::Index k = basis.basis.cols();
        const Eigen::Index n_params = pose_param_count + k;
        prior_precision = Eigen::VectorXd::Zero(n_params);
        prior_precision(0) = prior_precision(1) = 1.0 / (0.6 * 0.6); // weak: keeps pitch/yaw from running off
        for (Eigen::Index c = 0; c < k; ++c)
        {
            const double s = c < static_cast<Eigen::Index>(shape_units.size())
                                 ? options.shape_prior_sigma
                                 : options.animation_prior_sigma;
            prior_precision(pose_param_count + c) = 1.0 / (s * s);
        }
        model_points.resize(3, n);
        image_points.resize(2, n);
        target.resize(2, n);
        point_weight.resize(n);
        jacobian.resize(2 * n, n_params);
        weighted_jacobian.resize(2 * n, n_params);
        hessian.resize(n_params, n_params);
        damped.resize(n_params, n_params);
        gradient.resize(n_params);
        step.resize(n_params);
        q.resize(k);
        q_trial.resize(k);
        residual.resize(2 * n);
        solver = Eigen::LDLT<Eigen::MatrixXd>(n_params);
    }

    // Similarity alignment of the mean points (seen frontally) onto the targets: scale, roll, translation.
    [[nodiscard]] Pose initial_pose() const
    {
        const Eigen::Index n = basis.mean.cols();
        double w_sum = 0;
        Eigen::Vector2d mc = Eigen::Vector2d::Zero(), tc = Eigen::Vector2d::Zero();
        for (Eigen::Index p = 0; p < n; ++p)
        {
            const double w = point_weight(p);
            mc += w * Eigen::Vector2d(basis.mean(0, p), -basis.mean(1, p));
            tc += w * target.col(p);
            w_sum += w;
        }
        mc /= w_sum;
        tc /= w_sum;
        double a = 0, b = 0, norm = 0;
        for (Eigen::Index p = 0; p < n; ++p)
        {
            const double w = point_weight(p);
            const Eigen::Vector2d m = Eigen::Vector2d(basis.mean(0, p), -basis.mean(1, p)) - mc;
            const Eigen::Vector2d t = target.col(p) - tc;
            a += w * m.dot(t);
            b += w * (m.x() * t.y() - m.y() * t.x());
            norm += w * m.squaredNorm();
        }
        const double theta = std::atan2(b, a);
        Pose pose;
        pose.scale_px = std::hypot(a, b) / norm;
        pose.rotation_rad = Eigen::Vector3d(0, 0, -theta); // image rotation by theta = roll of -theta
        const Eigen::Vector2d rotated_mc(std::cos(theta) * mc.x() - std::sin(theta) * mc.y(),
                                         std::sin(theta) * mc.x() + std::cos(theta) * mc.y());
        pose.translation_px = tc - pose.scale_px * rotated_mc;
        return pose;
    }

    // Evaluates residuals (and, if wanted, the Jacobian) at (pose, q); returns the MAP cost.
    double evaluate(const Pose& pose, const Eigen::VectorXd& params_q, double data_precision,
                    bool with_jacobian)
    {
        project_with_jacobian(basis, pose, params_q, model_points, image_points, jacobian);
        (void)with_jacobian;
        double cost = 0;
        const Eigen::Index n = image_points.cols();
        for (Eigen::Index p = 0; p < n; ++p)
        {
            const Eigen::Vector2d r = image_points.col(p) - target.col(p);
            residual.segment<2>(2 * p) = point_weight(p) > 0 ? r : Eigen::Vector2d::Zero();
            cost += data_precision * point_weight(p) * r.squaredNorm() * (point_weight(p) > 0 ? 1.0 : 0.0);
        }
        const Eigen::Index k = params_q.size();
        cost += (prior_precision.tail(k).array() * params_q.array().square()).sum();
        cost += prior_precision(0) * pose.rotation_rad(0) * pose.rotation_rad(0) +
                prior_precision(1) * pose.rotation_rad(1) * pose.rotation_rad(1);
        return cost;
    }

    // Levenberg-Marquardt to the optimum; leaves the workspace (image_points, q) at the returned pose and
    // allocates nothing. `used`: the landmarks that entered the fit.
    Pose solve(const Eigen::Matrix2Xf& landmarks, int& used, int& iterations)
    {
        if (landmarks.cols() != landmark_count)
        {
            throw Error("fit: " + std::to_string(landmarks.cols()) + " landmarks given, the scheme has " +
                        std::to_string(landmark_count));
        }
        const Eigen::Index n = basis.mean.cols();
        used = 0;
        for (Eigen::Index p = 0; p < n; ++p)
        {
            const auto col = landmarks.col(landmark_of_point[static_cast<std::size_t>(p)]);
            const bool ok = std::isfinite(col.x()) && std::isfinite(col.y());
            target.col(p) = ok ? Eigen::Vector2d(col.cast<double>()) : Eigen::Vector2d::Zero();
            point_weight(p) = ok ? scheme_weight[static_cast<std::size_t>(p)] : 0.0;
            used += ok && point_weight(p) > 0 ? 1 : 0;
        }
        if (used < 4)
        {
            throw Error("fit: only " + std::to_string(used) +
                        " usable mapped landmarks, at least 4 are needed");
        }

        Pose pose = options.initial_pose ? *options.initial_pose : initial_pose();
        q.setZero();
        const double noise_px = options.landmark_noise * pose.scale_px;
        const double data_precision = 1.0 / (noise_px * noise_px);
        const Eigen::Index k = q.size();

        double cost = evaluate(pose, q, data_precision, true);
        double lambda = 1e-3;
        iterations = 0;
        for (; iterations < options.max_iterations; ++iterations)
        {
            // Normal equations of the weighted residual plus the Gaussian prior.
            for (Eigen::Index p = 0; p < n; ++p)
            {
                const double w = data_precision * point_weight(p);
                weighted_jacobian.middleRows<2>(2 * p) = w * jacobian.middleRows<2>(2 * p);
            }
            hessian.noalias() = weighted_jacobian.transpose() * jacobian;
            gradient.noalias() = weighted_jacobian.transpose() * residual;
            hessian.diagonal() += prior_precision;
            gradient(0) += prior_precision(0) * pose.rotation_rad(0);
            gradient(1) += prior_precision(1) * pose.rotation_rad(1);
            gradient.tail(k).array() += prior_precision.tail(k).array() * q.array();

            bool improved = false;
            double new_cost = cost;
            Pose trial;
            for (int attempt = 0; attempt < 10 && !improved; ++attempt)
            {
                damped = hessian;
                damped.diagonal() += lambda * hessian.diagonal().cwiseMax(1e-9);
                solver.compute(damped);
                step.noalias() = solver.solve(-gradient);
                trial = pose;
                trial.rotation_rad += step.head<3>();
                trial.scale_px += step(3);
                trial.translation_px += step.segment<2>(4);
                q_trial = q + step.tail(k);
                new_cost = evaluate(trial, q_trial, data_precision, true);
                if (new_cost < cost && std::isfinite(new_cost))
                {
                    improved = true;
                    lambda = std::max(lambda / 3.0, 1e-9);
                }
                else
                {
                    lambda *= 4.0;
                }
            }
            if (!improved)
            {
                evaluate(pose, q, data_precision, true); // restore the workspace at the best point
                break;
            }
            const double decrease = (cost - new_cost) / std::max(cost, 1e-300);
            pose = trial;
            q = q_trial;
            cost = new_cost;
            if (decrease < options.tolerance)
            {
                ++iterations;
                break;
            }
        }
        return pose;
    }

    FitResult fit(const Eigen::Matrix2Xf& landmarks)
    {
        int used = 0;
        int iterations = 0;
        const Pose pose = solve(landmarks, used, iterations);
        const Eigen::Index n = basis.mean.cols();
        const Eigen::Index k = q.size();
        FitResult result;
        result.pose = pose;
        result.iterations = iterations;
        result.landmarks_used = used;
        result.shape_params = fixed_shape;
        result.animation_params =
            Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model->animation_units.size()));
        const auto n_shape = static_cast<Eigen::Index>(basis.shape_units.size());
        for (Eigen::Index c = 0; c < n_shape; ++c)
        {
            result.shape_params(basis.shape_units[static_cast<std::size_t>(c)]) = q(c);
        }
        for (Eigen::Index c = n_shape; c < k; ++c)
        {
            result.animation_params(basis.animation_units[static_cast<std::size_t>(c - n_shape)]) = q(c);
        }
        const Eigen::Matrix3Xd g = deformation.shape_3d(result.shape_params, result.animation_params);
        result.shape_3d = g.cast<float>();
        result.shape_2d = project(pose, g).cast<float>();
        double sum_sq = 0;
        for (Eigen::Index p = 0; p < n; ++p)
        {
            if (point_weight(p) > 0)
            {
                sum_sq += (image_points.col(p) - target.col(p)).squaredNorm();
            }
        }
        result.rms_px = std::sqrt(sum_sq / used);
        return result;
    }
};

LandmarkFitter::LandmarkFitter(const Model& model, const LandmarkScheme& scheme, const FitOptions& options)
    : impl_(std::make_unique<Impl>(model, scheme, options))
{
}

LandmarkFitter::~LandmarkFitter() = default;
LandmarkFitter::LandmarkFitter(LandmarkFitter&&) noexcept = default;
LandmarkFitter& LandmarkFitter::operator=(LandmarkFitter&&) noexcept = default;

FitResult LandmarkFitter::fit(const Eigen::Matrix2Xf& landmarks)
{
    return impl_->fit(landmarks);
}

const Eigen::Matrix2Xd& LandmarkFitter::fit_points(const Eigen::Matrix2Xf& landmarks, Pose& pose)
{
    int used = 0;
    int iterations = 0;
    pose = impl_->solve(landmarks, used, iterations);
    return impl_->image_points;
}

const Deformation& LandmarkFitter::deformation() const
{
    return impl_->deformation;
}

FitResult fit_to_landmarks(const Model& model, const LandmarkScheme& scheme,
                           const Eigen::Matrix2Xf& landmarks, const FitOptions& options)
{
    LandmarkFitter fitter(model, scheme, options);
    return fitter.fit(landmarks);
}

} // namespace facedrive::candide

#include "interop/arkit_retarget.hpp"

#include "core/assets.hpp"
#include "core/error.hpp"
#include "core/json_file.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

namespace facedrive::interop
{
namespace
{
using nlohmann::json;

bool is_head_fap(int fap)
{
    return fap >= 48 && fap <= 50;
}
} // namespace

ArkitRetarget ArkitRetarget::load(const std::filesystem::path& file)
{
    const json root = read_json_file(file, "ARKit retargeting table");
    const std::string where = file.string();
    ArkitRetarget r;
    try
    {
        std::array<bool, arkit_shape_count> seen{};
        for (const json& s : root.at("shapes"))
        {
            const std::string name = s.at("name").get<std::string>();
            const auto shape = find_arkit_shape(name);
            if (!shape)
            {
                throw Error(where + ": shapes: '" + name + "' is not an ARKit blendshape");
            }
            if (seen[static_cast<std::size_t>(*shape)])
            {
                throw Error(where + ": shapes: '" + name + "' is listed twice");
            }
            seen[static_cast<std::size_t>(*shape)] = true;
            for (const json& f : s.at("faps"))
            {
                const int fap = f.at(0).get<int>();
                const double value = f.at(1).get<double>();
                if (fap < 3 || fap > mpeg4::fap_count || is_head_fap(fap) || !std::isfinite(value) ||
                    value == 0)
                {
                    throw Error(
                        where + ": shapes: '" + name + "': FAP " + std::to_string(fap) +
                        " must be 3..68 but not 48-50 (head pose comes from the angles), with a finite "
                        "nonzero value");
                }
                r.matrix_(*shape, fap - 1) = value;
                r.driven_.set(static_cast<std::size_t>(fap - 1));
            }
        }
        for (int k = 0; k < arkit_shape_count; ++k)
        {
            if (!seen[static_cast<std::size_t>(k)])
            {
                throw Error(where + ": shapes: '" + std::string(arkit_shape_names()[k]) + "' is missing");
            }
        }
        for (const json& a : root.at("angles").at("channels"))
        {
            const std::string column = a.at("column").get<std::string>();
            const auto channel = find_pose_channel(column);
            const int fap = a.at("fap").get<int>();
            const double scale = a.at("fap_units_per_radian").get<double>();
            if (!channel || fap < 3 || fap > mpeg4::fap_count || !mpeg4::fap_info({fap}).is_rotation ||
                !std::isfinite(scale) || scale == 0)
            {
                throw Error(where + ": angles: '" + column + "' -> FAP " + std::to_string(fap) +
                            ": expected a Live Link angle column, a rotation FAP and a nonzero scale");
            }
            r.angles_.push_back({*channel, mpeg4::FapId{fap}, scale});
        }
        const json& inv = root.at("inverse");
        r.inverse_.ridge = inv.at("ridge").get<double>();
        r.inverse_.max_iterations = inv.at("max_iterations").get<int>();
        r.inverse_.tolerance = inv.at("tolerance").get<double>();
        if (!(r.inverse_.ridge > 0) || r.inverse_.max_iterations < 1 || !(r.inverse_.tolerance > 0))
        {
            throw Error(where + ": inverse: ridge and tolerance must be > 0, max_iterations >= 1");
        }
        const json& cal = root.at("calibration");
        CalibrationSettings& c = r.calibration_;
        c.arkit_rest_percentile = cal.at("arkit_rest_percentile").get<double>();
        c.arkit_extent_percentile = cal.at("arkit_extent_percentile").get<double>();
        c.arkit_min_extent = cal.at("arkit_min_extent").get<double>();
        c.fap_extent_percentile = cal.at("fap_extent_percentile").get<double>();
        c.fap_min_extent_fraction = cal.at("fap_min_extent_fraction").get<double>();
        for (const double p : {c.arkit_rest_percentile, c.arkit_extent_percentile, c.fap_extent_percentile})
        {
            if (!(p >= 0 && p <= 100))
            {
                throw Error(where + ": calibration: percentiles must be 0..100");
            }
        }
        if (c.arkit_rest_percentile >= c.arkit_extent_percentile || !(c.arkit_min_extent > 0) ||
            !(c.fap_min_extent_fraction > 0))
        {
            throw Error(where + ": calibration: the rest percentile must be below the extent percentile, the "
                                "minimum extents > 0");
        }
        for (const json& p : root.at("vrm0_presets").at("presets"))
        {
            VrmPreset preset{p.at("name").get<std::string>(), {}};
            for (const json& s : p.at("shapes"))
            {
                const std::string name = s.at(0).get<std::string>();
                const auto shape = find_arkit_shape(name);
                if (!shape)
                {
                    throw Error(where + ": vrm0_presets: " + preset.name + ": unknown shape '" + name + "'");
                }
                preset.shapes.emplace_back(*shape, s.at(1).get<float>());
            }
            r.vrm_.push_back(std::move(preset));
        }
    }
    catch (const json::exception& e)
    {
        throw Error(where + ": malformed retargeting table: " + e.what());
    }
    return r;
}

ArkitRetarget ArkitRetarget::load_default()
{
    return load(data_path("interop/arkit_faps.json"));
}

double ArkitRetarget::largest_value(int fap_index, bool negative) const
{
    const auto column = matrix_.col(fap_index);
    return negative ? std::max(0.0, -column.minCoeff()) : std::max(0.0, column.maxCoeff());
}

void ArkitRetarget::to_faps(const ArkitFrame& arkit, mpeg4::FapFrame& out, bool round) const
{
    const Eigen::Map<const Eigen::Matrix<float, arkit_shape_count, 1>> w(arkit.weights.data());
    const Eigen::Matrix<double, mpeg4::fap_count, 1> values = matrix_.transpose() * w.cast<double>();
    out.mask.reset();
    out.values.fill(0.0);
    for (int i = 2; i < mpeg4::fap_count; ++i)
    {
        if (driven_.test(static_cast<std::size_t>(i)))
        {
            out.mask.set(static_cast<std::size_t>(i));
            out.values[static_cast<std::size_t>(i)] = values(i);
        }
    }
    for (const AngleMapping& a : angles_)
    {
        const bool head = a.channel <= PoseChannel::HeadRoll;
        if (head ? arkit.has_head_pose : arkit.has_eye_pose)
        {
            out.mask.set(static_cast<std::size_t>(a.fap.index()));
            out.values[static_cast<std::size_t>(a.fap.index())] =
                a.fap_units_per_radian * arkit.angle(a.channel);
        }
    }
    if (round)
    {
        for (double& v : out.values)
        {
            v = std::round(v) + 0.0; // + 0.0: no negative zero
        }
    }
}

void ArkitRetarget::angles_from_faps(const mpeg4::FapFrame& faps, ArkitFrame& out) const
{
    bool head = false, eye = false;
    out.pose.fill(0.0f);
    for (const AngleMapping& a : angles_)
    {
        if (faps.has(a.fap))
        {
            out.pose[static_cast<std::size_t>(a.channel)] =
                static_cast<float>(faps.value(a.fap) / a.fap_units_per_radian);
            (a.channel <= PoseChannel::HeadRoll ? head : eye) = true;
        }
    }
    out.has_head_pose = head;
    out.has_eye_pose = eye;
}

ArkitSolver::ArkitSolver(const ArkitRetarget& retarget) : retarget_(retarget)
{
    for (int f = 0; f < mpeg4::fap_count; ++f)
    {
        const double largest = retarget.matrix().col(f).cwiseAbs().maxCoeff();
        inverse_scale_(f) = largest > 0 ? 1.0 / largest : 0.0;
    }
}

void ArkitSolver::rebuild(const std::bitset<mpeg4::fap_count>& used)
{
    used_ = used;
    built_ = true;
    scaled_.setZero();
    for (int f = 0; f < mpeg4::fap_count; ++f)
    {
        if (used.test(static_cast<std::size_t>(f)))
        {
            scaled_.col(f) = retarget_.matrix().col(f) * (inverse_scale_(f) * inverse_scale_(f));
        }
    }
    normal_.noalias() = scaled_ * retarget_.matrix().transpose();
    normal_.diagonal().array() += retarget_.inverse().ridge;
}

void ArkitSolver::solve(const mpeg4::FapFrame& faps, ArkitFrame& out)
{
    const std::bitset<mpeg4::fap_count> used = faps.mask & retarget_.driven_faps();
    if (!built_ || used != used_)
    {
        rebuild(used);
    }
    const Eigen::Map<const Eigen::Matrix<double, mpeg4::fap_count, 1>> values(faps.values.data());
    const Weights b = scaled_ * values;
    const InverseSettings& settings = retarget_.inverse();
    // Projected Newton on the box [0, 1] (Bertsekas): the variables at a bound whose gradient pushes out
    // stay fixed, a Newton step moves the others, a projected backtracking line search keeps it descending.
    // The normal matrix is positive definite (ridge), so every step is well defined; a few iterations
    // reach the exact minimiser. Fixed-size matrices: nothing is allocated.
    auto objective = [&](const Weights& w) { return 0.5 * w.dot(normal_ * w) - b.dot(w); };
    weights_ = weights_.cwiseMax(0.0).cwiseMin(1.0);
    for (int iteration = 0; iteration < settings.max_iterations; ++iteration)
    {
        const Weights gradient = normal_ * weights_ - b;
        double largest = 0;
        for (int i = 0; i < arkit_shape_count; ++i)
        {
            const double g = gradient(i);
            active_[i] = (weights_(i) <= 0.0 && g > 0) || (weights_(i) >= 1.0 && g < 0);
            largest = std::max(largest, active_[i] ? 0.0 : std::abs(g));
        }
        if (largest < settings.tolerance)
        {
            break;
        }
        hessian_ = normal_;
        Weights rhs = -gradient;
        for (int i = 0; i < arkit_shape_count; ++i)
        {
            if (active_[i])
            {
                hessian_.row(i).setZero();
                hessian_.col(i).setZero();
                hessian_(i, i) = 1.0;
                rhs(i) = 0.0;
            }
        }
        factor_.compute(hessian_);
        const Weights step = factor_.solve(rhs);
        const double f0 = objective(weights_);
        double alpha = 1.0;
        Weights next = weights_;
        for (int k = 0; k < 30; ++k, alpha *= 0.5)
        {
            next = (weights_ + alpha * step).cwiseMax(0.0).cwiseMin(1.0);
            if (objective(next) <= f0 + 1e-4 * gradient.dot(next - weights_))
            {
                break;
            }
        }
        weights_ = next;
    }
    for (int i = 0; i < arkit_shape_count; ++i)
    {
        out.weights[static_cast<std::size_t>(i)] = static_cast<float>(weights_(i));
    }
    retarget_.angles_from_faps(faps, out);
}

ArkitFrame ArkitSolver::solve(const mpeg4::FapFrame& faps)
{
    ArkitFrame out;
    solve(faps, out);
    return out;
}

void vrm_preset_values(const ArkitRetarget& retarget, const ArkitFrame& frame, std::vector<float>& out)
{
    const auto& presets = retarget.vrm_presets();
    out.resize(presets.size());
    for (std::size_t p = 0; p < presets.size(); ++p)
    {
        float sum = 0;
        for (const auto& [shape, weight] : presets[p].shapes)
        {
            sum += weight * frame.weights[static_cast<std::size_t>(shape)];
        }
        out[p] = std::clamp(sum, 0.0f, 1.0f);
    }
}

} // namespace facedrive::interop

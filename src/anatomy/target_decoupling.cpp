// Decoupling of overlapping morph targets by a soft partition of their motion among the feature points.
#include "anatomy/target_decoupling.hpp"

#include "mpeg4/fap_frame.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

namespace facedrive::anatomy
{
namespace
{

// FAP j's value at its feature point in target k, per unit of k's weight.
double cross_value(const afm::MorphTarget& k, int fap_j, const FeaturePoint& j, const mpeg4::FapuSet& fapu)
{
    const Eigen::Vector3d d = k.position_deltas.col(j.vertex).cast<double>();
    return mpeg4::fap_value_from_displacement(mpeg4::FapId{fap_j}, d, fapu) / k.reference_value;
}

double largest_cross(const std::vector<afm::MorphTarget>& targets, const std::vector<std::size_t>& members,
                     const std::vector<int>& faps, const std::map<int, FeaturePoint>& points,
                     const mpeg4::FapuSet& fapu)
{
    double largest = 0;
    for (std::size_t j = 0; j < members.size(); ++j)
    {
        for (std::size_t k = 0; k < members.size(); ++k)
        {
            if (j != k)
            {
                largest = std::max(
                    largest, std::abs(cross_value(targets[members[k]], faps[j], points.at(faps[j]), fapu)));
            }
        }
    }
    return largest;
}

} // namespace

std::vector<DecouplingReport> decouple_targets(std::vector<afm::MorphTarget>& targets,
                                               const std::vector<std::vector<int>>& groups,
                                               const Eigen::Matrix3Xf& neutral,
                                               const std::map<int, FeaturePoint>& feature_points,
                                               const mpeg4::FapuSet& fapu)
{
    std::vector<DecouplingReport> out;
    for (const auto& group : groups)
    {
        for (const bool negative : {false, true})
        {
            std::vector<std::size_t> members;
            DecouplingReport report;
            report.negative = negative;
            for (const int fap : group)
            {
                for (std::size_t t = 0; t < targets.size(); ++t)
                {
                    if (targets[t].fap == fap && (targets[t].reference_value < 0) == negative &&
                        feature_points.contains(fap))
                    {
                        members.push_back(t);
                        report.faps.push_back(fap);
                    }
                }
            }
            const std::size_t n = members.size();
            if (n < 2)
            {
                continue;
            }
            report.largest_cross = largest_cross(targets, members, report.faps, feature_points, fapu);
            // The shares change over the smallest distance between two of the group's feature points: a
            // narrower partition cuts the lip into strips that tear apart between feature points (seen on
            // ICT at half that width), a wider one leaves more of the neighbours' motion in each target.
            float spacing = std::numeric_limits<float>::infinity();
            for (std::size_t a = 0; a < n; ++a)
            {
                for (std::size_t b = a + 1; b < n; ++b)
                {
                    spacing = std::min(spacing, (feature_points.at(report.faps[a]).position -
                                                 feature_points.at(report.faps[b]).position)
                                                    .norm());
                }
            }
            // One field for the whole group, each member's normalised to move its own feature point by one
            // FAP unit, averaged: the members were made by different muscles, and partitioning different
            // fields shears the skin where the shares cross over (across the lip between its inner and outer
            // contour, a fraction of a lip's height wide), which a value several times the reference turns
            // into folds, the lower lip hanging as a flap. With one field the shares of a frame that sets the
            // whole group add up to a smooth motion.
            Eigen::Matrix3Xf shared = Eigen::Matrix3Xf::Zero(3, neutral.cols());
            int contributors = 0;
            for (std::size_t k = 0; k < n; ++k)
            {
                const auto& target = targets[members[k]];
                const double own = cross_value(target, target.fap, feature_points.at(target.fap), fapu);
                if (own > 0.5)
                {
                    shared += target.position_deltas *
                              static_cast<float>(1.0 / (own * std::abs(target.reference_value)));
                    ++contributors;
                }
            }
            if (contributors > 0)
            {
                for (std::size_t k = 0; k < n; ++k)
                {
                    auto& target = targets[members[k]];
                    target.position_deltas =
                        shared * static_cast<float>(std::abs(target.reference_value) / contributors);
                }
            }
            const float inv_width2 = 1.0f / (spacing * spacing);
            std::vector<float> d2(n), share(n);
            for (Eigen::Index v = 0; v < neutral.cols(); ++v)
            {
                float nearest = std::numeric_limits<float>::infinity();
                for (std::size_t k = 0; k < n; ++k)
                {
                    d2[k] = (neutral.col(v) - feature_points.at(report.faps[k]).position).squaredNorm();
                    nearest = std::min(nearest, d2[k]);
                }
                float total = 0;
                for (std::size_t k = 0; k < n; ++k)
                {
                    share[k] = std::exp(-(d2[k] - nearest) * inv_width2);
                    total += share[k];
                }
                for (std::size_t k = 0; k < n; ++k)
                {
                    targets[members[k]].position_deltas.col(v) *= share[k] / total;
                }
            }
            // Scale the shares so that a frame setting the whole group to one value moves every member's
            // feature point by that value (real streams set the whole group together): M c = 1 with M(j, k)
            // = member k's value at j's feature point per unit weight. Rescaling each member on its own to
            // reach its reference alone instead overshoots where the shares overlap, the lip pulled into a W.
            Eigen::MatrixXd response(n, n);
            for (std::size_t j = 0; j < n; ++j)
            {
                for (std::size_t k = 0; k < n; ++k)
                {
                    response(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(k)) = cross_value(
                        targets[members[k]], report.faps[j], feature_points.at(report.faps[j]), fapu);
                }
            }
            const Eigen::VectorXd scale = response.colPivHouseholderQr().solve(Eigen::VectorXd::Ones(n));
            const bool usable = scale.allFinite() && scale.minCoeff() > 0.25 && scale.maxCoeff() < 4.0;
            for (std::size_t k = 0; k < n; ++k)
            {
                auto& target = targets[members[k]];
                const double own = cross_value(target, target.fap, feature_points.at(target.fap), fapu);
                if (usable)
                {
                    target.position_deltas *= static_cast<float>(scale(static_cast<Eigen::Index>(k)));
                }
                else if (own > 0.5)
                {
                    target.position_deltas *= static_cast<float>(1.0 / own);
                }
            }
            report.largest_after = largest_cross(targets, members, report.faps, feature_points, fapu);
            out.push_back(std::move(report));
        }
    }
    return out;
}

} // namespace facedrive::anatomy

namespace facedrive::anatomy
{
namespace
{

// FAP `fap`'s value at its feature point in `deltas` (a target's motion at its reference value).
double value_at(const Eigen::Matrix3Xf& deltas, int fap, const FeaturePoint& point,
                const mpeg4::FapuSet& fapu)
{
    const Eigen::Vector3d d = deltas.col(point.vertex).cast<double>();
    return mpeg4::fap_value_from_displacement(mpeg4::FapId{fap}, d, fapu);
}

// The target of `fap` that moves its feature point the way `value` does (the jaw's motion of the lip), or
// its only target; none: targets.size(). The jaw gives up the lip's motion in the field of the target that a
// stream sets with the jaw open (FAP 5 < 0 lowers the lower lip), so that such a frame adds back the same
// field and the lips move as the jaw carried them, with no seam between two muscles' fields (the opposite
// target, the lip raised by the orbicularis oris, folded 32 of Lee Perry-Smith's 2,838 mouth triangles at
// FAP 3 = 768 with the lower lip at -966).
std::size_t following_target(const std::vector<afm::MorphTarget>& targets, int fap, double value)
{
    std::size_t found = targets.size();
    for (std::size_t t = 0; t < targets.size(); ++t)
    {
        if (targets[t].fap != fap)
        {
            continue;
        }
        if (found == targets.size() || targets[t].reference_value * value > 0)
        {
            found = t;
        }
    }
    return found;
}

// The largest value the held FAPs read in `target`, per unit of the target's own FAP.
double largest_held_value(const afm::MorphTarget& target, const std::vector<int>& held,
                          const std::map<int, FeaturePoint>& points, const mpeg4::FapuSet& fapu)
{
    double largest = 0;
    for (const int fap : held)
    {
        largest = std::max(largest, std::abs(value_at(target.position_deltas, fap, points.at(fap), fapu)));
    }
    return largest / std::abs(target.reference_value);
}

// A report on `target` holding `held`, with the values before the hold.
HeldPointsReport report_before(const afm::MorphTarget& target, const std::vector<int>& held,
                               const std::map<int, FeaturePoint>& points, const mpeg4::FapuSet& fapu)
{
    HeldPointsReport report;
    report.fap = target.fap;
    report.reference_value = target.reference_value;
    report.held_faps = held;
    report.largest_before = largest_held_value(target, held, points, fapu);
    return report;
}

bool is_moving(const afm::MorphTarget& target, const std::vector<int>& moving_faps)
{
    return std::find(moving_faps.begin(), moving_faps.end(), target.fap) != moving_faps.end();
}

} // namespace

std::vector<HeldPointsReport> hold_feature_points(std::vector<afm::MorphTarget>& targets,
                                                  const std::vector<int>& moving_faps,
                                                  const std::vector<int>& held_faps,
                                                  const std::map<int, FeaturePoint>& feature_points,
                                                  const mpeg4::FapuSet& fapu)
{
    std::vector<int> lips;
    for (const int fap : held_faps)
    {
        if (feature_points.contains(fap) && following_target(targets, fap, 0) < targets.size() &&
            std::find(moving_faps.begin(), moving_faps.end(), fap) == moving_faps.end())
        {
            lips.push_back(fap);
        }
    }
    std::vector<HeldPointsReport> out;
    const auto n = static_cast<Eigen::Index>(lips.size());
    if (n == 0)
    {
        return out;
    }
    std::vector<std::size_t> holders(lips.size());
    Eigen::VectorXd jaw_values(n);
    Eigen::MatrixXd response(n, n);
    for (auto& jaw : targets)
    {
        if (!is_moving(jaw, moving_faps))
        {
            continue;
        }
        HeldPointsReport report = report_before(jaw, lips, feature_points, fapu);
        for (Eigen::Index f = 0; f < n; ++f)
        {
            const int fap = lips[static_cast<std::size_t>(f)];
            jaw_values(f) = value_at(jaw.position_deltas, fap, feature_points.at(fap), fapu);
            holders[static_cast<std::size_t>(f)] = following_target(targets, fap, jaw_values(f));
        }
        // response(f, g): lip FAP f's value at its point in holder g at its reference value. Lips of one
        // decoupled group answer each other's points nearly as much as their own, so the least-squares
        // system gets a small ridge (a millionth of its mean diagonal) against a near-singular pair.
        for (Eigen::Index f = 0; f < n; ++f)
        {
            const int fap = lips[static_cast<std::size_t>(f)];
            for (Eigen::Index g = 0; g < n; ++g)
            {
                response(f, g) = value_at(targets[holders[static_cast<std::size_t>(g)]].position_deltas, fap,
                                          feature_points.at(fap), fapu);
            }
        }
        Eigen::MatrixXd normal = response.transpose() * response;
        normal.diagonal().array() += 1e-6 * normal.trace() / static_cast<double>(n);
        const Eigen::VectorXd weights = normal.ldlt().solve(-response.transpose() * jaw_values);
        if (!weights.allFinite())
        {
            continue;
        }
        for (Eigen::Index g = 0; g < n; ++g)
        {
            jaw.position_deltas += static_cast<float>(weights(g)) *
                                   targets[holders[static_cast<std::size_t>(g)]].position_deltas;
        }
        report.largest_after = largest_held_value(jaw, lips, feature_points, fapu);
        out.push_back(std::move(report));
    }
    return out;
}

namespace
{

// Wendland's C2 function of r = distance / support: positive definite in 3D, 1 at 0, 0 from 1 on.
float wendland_c2(float r)
{
    if (r >= 1.0f)
    {
        return 0.0f;
    }
    const float s = 1.0f - r;
    return s * s * s * s * (4.0f * r + 1.0f);
}

} // namespace

std::vector<HeldPointsReport>
hold_feature_points_smoothly(std::vector<afm::MorphTarget>& targets, const std::vector<int>& moving_faps,
                             const std::vector<int>& held_faps, const Eigen::Matrix3Xf& neutral, float radius,
                             const std::map<int, FeaturePoint>& feature_points, const mpeg4::FapuSet& fapu)
{
    // Centres, one per vertex (two FAPs read at one vertex count once): the held points, where the fade is
    // 1, then the moving FAPs' own points, where it is 0 so that each target still moves its own point by
    // its value.
    std::vector<int> held;
    std::vector<Eigen::Index> centres;
    const auto add_centre = [&](Eigen::Index vertex)
    {
        if (std::find(centres.begin(), centres.end(), vertex) == centres.end())
        {
            centres.push_back(vertex);
        }
    };
    for (const int fap : held_faps)
    {
        if (feature_points.contains(fap) &&
            std::find(moving_faps.begin(), moving_faps.end(), fap) == moving_faps.end())
        {
            held.push_back(fap);
            add_centre(feature_points.at(fap).vertex);
        }
    }
    const std::size_t held_centres = centres.size();
    for (const int fap : moving_faps)
    {
        if (feature_points.contains(fap))
        {
            add_centre(feature_points.at(fap).vertex);
        }
    }
    std::vector<HeldPointsReport> out;
    const auto n = static_cast<Eigen::Index>(centres.size());
    if (held_centres == 0 || !(radius > 0))
    {
        return out;
    }
    // b = sum_j a_j phi(|x - c_j| / radius), 1 at the held centres and 0 at the kept ones. Centres a tenth
    // of the support apart with the same value (a corner's inner and outer points) make the system nearly
    // singular, but the solution stays smooth (about 1/2 each); the ridge only guards an exact tie.
    Eigen::MatrixXd gram(n, n);
    for (Eigen::Index i = 0; i < n; ++i)
    {
        for (Eigen::Index j = 0; j < n; ++j)
        {
            gram(i, j) = wendland_c2((neutral.col(centres[static_cast<std::size_t>(i)]) -
                                      neutral.col(centres[static_cast<std::size_t>(j)]))
                                         .norm() /
                                     radius);
        }
    }
    gram.diagonal().array() += 1e-9;
    Eigen::VectorXd value = Eigen::VectorXd::Zero(n);
    value.head(static_cast<Eigen::Index>(held_centres)).setOnes();
    const Eigen::VectorXd amplitude = gram.ldlt().solve(value);
    if (!amplitude.allFinite())
    {
        return out;
    }
    Eigen::VectorXf keep = Eigen::VectorXf::Ones(neutral.cols());
    for (Eigen::Index v = 0; v < neutral.cols(); ++v)
    {
        double b = 0;
        for (Eigen::Index j = 0; j < n; ++j)
        {
            b += amplitude(j) *
                 wendland_c2((neutral.col(v) - neutral.col(centres[static_cast<std::size_t>(j)])).norm() /
                             radius);
        }
        keep(v) = static_cast<float>(1.0 - std::clamp(b, 0.0, 1.0));
    }
    for (auto& target : targets)
    {
        if (!is_moving(target, moving_faps))
        {
            continue;
        }
        HeldPointsReport report = report_before(target, held, feature_points, fapu);
        target.position_deltas = target.position_deltas.array().rowwise() * keep.transpose().array();
        report.largest_after = largest_held_value(target, held, feature_points, fapu);
        out.push_back(std::move(report));
    }
    return out;
}

} // namespace facedrive::anatomy

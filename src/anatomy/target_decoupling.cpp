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

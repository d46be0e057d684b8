// Facial muscles placed on a tissue model from their specs (muscles.json): linear muscles (Waters 1987,
// ANATOMY.md 2.1: a bony origin, a skin insertion, a force toward the origin within a raised-cosine
// influence area around the insertion, tangential to the skin), sphincter segments (Waters' sphincter,
// ANATOMY.md 2.2: a force toward the centre of an ellipse fitted to FDPs, in a band of elliptic radius and
// an angular sector) and pressure fields (cheek inflation, lip eversion). Each muscle is a force field per
// unit activation on the surface nodes; activation scales it linearly.
#pragma once

#include "anatomy/anatomy_config.hpp"
#include "anatomy/tissue_model.hpp"

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace facedrive::anatomy
{

struct Muscle
{
    std::string name;
    MuscleKind kind = MuscleKind::Linear;
    Eigen::Vector3d origin = Eigen::Vector3d::Zero();    // linear: bony attachment; others: centre
    Eigen::Vector3d insertion = Eigen::Vector3d::Zero(); // skin point the muscle acts on most
    std::uint32_t insertion_node = 0;
    double rest_length =
        0; // |insertion - origin|; a sphincter's ring radius at the insertion; a pressure's influence radius
    double max_contraction = 0;       // fraction of rest_length
    std::vector<std::uint32_t> nodes; // surface nodes with force, ascending
    Eigen::Matrix3Xd force;           // 3 x nodes.size(), per unit activation
};

// Muscles whose FDPs the head has; the others are skipped (their names returned in `skipped`).
[[nodiscard]] std::vector<Muscle> build_muscles(const TissueModel& model,
                                                const std::vector<MuscleSpec>& specs,
                                                std::vector<std::string>* skipped = nullptr);

// The shortening (linear) or relative displacement (others) of a muscle when its insertion node moves by
// `insertion_displacement`.
[[nodiscard]] double muscle_contraction(const Muscle& muscle, const Eigen::Vector3d& insertion_displacement);

} // namespace facedrive::anatomy

// Accuracy of fitted landmarks against a hand-placed markup, per point group of the scheme (brows, eyes,
// nose, mouth, jaw) and overall: the mean point-to-point distance divided by the markup's own
// outer-eye-corner distance (the scheme's "normaliser", TRACKING.md 1.4). A tracked mesh is compared
// through the scheme's landmark map (candide::landmarks_on), so every annotated point the model carries
// counts, not only the FDPs of fdp_accuracy.hpp.
#pragma once

#include "candide/landmark_scheme.hpp"

#include <Eigen/Core>
#include <vector>

namespace facedrive::track
{

struct LandmarkError
{
    double mean = 0;               // over every compared point, normalised
    std::vector<double> per_group; // scheme.groups order, normalised (NaN for a group with no point)
    std::vector<int> group_points; // points compared per group
    double reference_px = 0;       // the normalising distance in the markup
    int points = 0;                // points compared
};

// Compares `predicted` with `annotated` (both 2 x scheme.landmark_count; columns NaN in either are
// skipped). Throws Error when the sizes differ from the scheme or the scheme has no normaliser.
[[nodiscard]] LandmarkError landmark_error(const Eigen::Matrix2Xf& predicted,
                                           const Eigen::Matrix2Xf& annotated,
                                           const candide::LandmarkScheme& scheme);

// Running sums of LandmarkError over images: each image's mean and group means averaged with equal weight.
struct LandmarkErrorSummary
{
    double mean = 0;
    std::vector<double> per_group;
    int images = 0;

    void add(const LandmarkError& e);
    [[nodiscard]] LandmarkErrorSummary averaged() const; // sums divided by `images`
};

} // namespace facedrive::track

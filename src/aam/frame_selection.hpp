// Choosing training frames that cover the variety of shapes in a clip rather than the first N: shapes are
// Procrustes-normalised (pose removed), implausible ones (far from the mean: detector or landmark
// failures) are dropped, then farthest-point sampling (Gonzalez 1985, a 2-approximation of the k-centre
// clustering) starting from the most typical shape picks frames spread over the shape space.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace facedrive::aam
{

struct FrameSelectionOptions
{
    // Shapes whose Procrustes distance from the mean (shapes scaled to unit norm) exceeds both this many
    // times the median distance and `min_outlier_distance` are treated as landmark failures and never
    // selected. (Real expressions stay well below 0.3; scrambled or misplaced point sets are near 1.)
    float outlier_factor = 3.0f;
    float min_outlier_distance = 0.3f;
};

// Indices (ascending) of min(count, usable) shapes. All shapes must have the same point count.
[[nodiscard]] std::vector<int> select_varied_shapes(const std::vector<Eigen::Matrix2Xf>& shapes, int count,
                                                    const FrameSelectionOptions& options = {});

} // namespace facedrive::aam

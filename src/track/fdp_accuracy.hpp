// Accuracy of tracked shapes against hand-placed landmarks: the MPEG-4 feature points that both the
// Candide-3 mesh (candide/fdp_map.hpp) and a landmark markup carry (data/track/<scheme>_fdp.json), with
// the mean point-to-point error divided by a reference distance (the outer eye corners, as is usual for
// face alignment; TRACKING.md 1.4).
#pragma once

#include "candide/fdp_map.hpp"

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace facedrive::track
{

struct FdpLandmarkPair
{
    std::string fdp;  // "3.12"
    int landmark = 0; // 0-based index in the markup's point files
};

struct FdpLandmarkTable
{
    std::string scheme;
    std::vector<FdpLandmarkPair> points;
    std::string normaliser_a, normaliser_b; // the reference distance's two feature points
};

// Loads and validates data/track/<scheme>_fdp.json (every fdp must be carried by `fdp_map`). Throws Error
// "FILE: entry K: ..." when malformed.
[[nodiscard]] FdpLandmarkTable load_fdp_landmark_table(const std::filesystem::path& path,
                                                       const candide::FdpMap& fdp_map);
[[nodiscard]] FdpLandmarkTable load_scheme_fdp_table(std::string_view scheme, const candide::FdpMap& fdp_map);

struct FdpError
{
    double mean = 0;               // mean point error / reference distance
    double max = 0;                // largest point error / reference distance
    double reference_px = 0;       // the reference distance in the landmarks
    std::vector<double> per_point; // table order, normalised
};

// Errors of a 2 x 113 shape against the markup's landmarks (2 x landmark count). Throws Error when a
// landmark index is out of range.
[[nodiscard]] FdpError fdp_error(const Eigen::Matrix2Xf& shape, const Eigen::Matrix2Xf& landmarks,
                                 const FdpLandmarkTable& table, const candide::FdpMap& fdp_map);

} // namespace facedrive::track

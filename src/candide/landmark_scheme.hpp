// Landmark schemes (iBUG-300W 68 points as dlib produces them; the 58-point IMM-style markup of Cootes'
// sample set) mapped onto the Candide-3 surface, loaded from data/landmarks/<name>_to_candide.json.
// (PTS landmark files are read by core/pts_file.hpp.)
#pragma once

#include "candide/surface_point.hpp"
#include "core/pts_file.hpp"

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace facedrive::candide
{

// A named run of landmarks (first..last, inclusive) evaluated together, e.g. "brows".
struct LandmarkGroup
{
    std::string name;
    int first = 0;
    int last = 0;
};

struct LandmarkScheme
{
    std::string name;       // "ibug68"
    int landmark_count = 0; // points in the scheme's files (mapped or not)
    // Per landmark (0-based): where it sits on Candide-3, or nullopt when it has no stable counterpart
    // (e.g. a silhouette point); unmapped landmarks are ignored by the fit.
    std::vector<std::optional<SurfacePoint>> points;
    std::vector<std::string> notes; // per landmark, what it is ("outer corner of the face's left eye")
    // Relative weight of each landmark in the fit (1 by default; lower for less reliable contours).
    std::vector<float> weights;
    // Point groups for accuracy tables and the two landmarks whose distance normalises errors (the outer
    // eye corners); empty / {-1, -1} when the file gives none.
    std::vector<LandmarkGroup> groups;
    std::array<int, 2> normaliser{-1, -1};
    // Whether the AAM mesh trained on this scheme's points is refined for it (candide/refined_mesh.hpp):
    // a vertex for every landmark part-way along an edge. Optional "refine_aam_mesh" in the file.
    bool refine_aam_mesh = true;
};

// The scheme's landmarks on a mesh shape (2 x N): 2 x landmark_count, NaN columns for unmapped landmarks.
[[nodiscard]] Eigen::Matrix2Xf landmarks_on(const Eigen::Matrix2Xf& shape, const LandmarkScheme& scheme);

// Loads data/landmarks/<name>_to_candide.json for name "ibug68" or "cootes58"; throws Error for an
// unknown name or a malformed file.
[[nodiscard]] LandmarkScheme load_scheme(std::string_view name);

// Loads a scheme file and validates it against a model with `vertex_count` vertices (ids in range,
// weights summing to 1, landmark indices unique and < landmark_count, groups and normaliser in range). Throws
// Error "FILE: entry K: ...".
[[nodiscard]] LandmarkScheme load_scheme_file(const std::filesystem::path& path, int vertex_count = 113);

} // namespace facedrive::candide

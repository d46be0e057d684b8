// Automatic MPEG-4 feature points for a head mesh: find the face direction (render candidate views and
// keep the one where Viola-Jones finds the largest face), render it frontally (textured when a texture is
// given, shaded otherwise), find the 68 iBUG landmarks with dlib's shape predictor, lift them onto the mesh
// (surface_lift.hpp), and derive the FDPs of groups 2-5, 8, 9, 10-11 by the rules in
// data/heads/ibug68_to_fdp.json (landmark, midpoint, surface extreme, part geometry such as the front of an
// eyeball). Every point records how it was obtained; a user can override it by editing the file.
#pragma once

#include "core/progress.hpp"
#include "head/head_description.hpp"
#include "head/mesh.hpp"

#include <Eigen/Core>
#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace facedrive::annotate
{

// data/heads/ibug68_to_fdp.json in the source tree ($FACEDRIVE_DATA overrides the data directory).
[[nodiscard]] std::filesystem::path default_fdp_rules_path();

struct AutoFdpOptions
{
    std::filesystem::path texture; // diffuse texture (empty: the mesh's own, if any)
    std::filesystem::path rules = default_fdp_rules_path();
    // The texture's v runs downward (v = 0 at the top): nullopt decides by comparing landmarks found on the
    // shaded and on both textured renderings.
    std::optional<bool> texture_flip_v;
    std::optional<head::FaceFrame> frame;  // known model -> face frame; nullopt: found automatically
    std::optional<double> metres_per_unit; // nullopt: estimated from the eye separation (63 mm)
    int render_size_px = 800;              // square frontal rendering the landmarks are found on
    ProgressCallback progress;
};

struct AutoFdpResult
{
    head::HeadDescription description; // mesh path, frame, FDPs, parts
    Eigen::Matrix2Xf landmarks_px;     // 2 x 68 on the frontal rendering
    std::vector<std::optional<std::uint32_t>>
        landmark_vertices;            // 68 nearest mesh vertices (nullopt: off mesh)
    cv::Mat frontal_bgr;              // the rendering the landmarks were found on
    std::vector<std::string> report;  // one line per FDP: name, method, note
    std::string orientation_evidence; // how the frame was chosen
};

// `mesh_path` is stored in the description as given (use "assets:..." to keep it portable). Throws Error
// when no face is found in any view or the rules file is malformed.
[[nodiscard]] AutoFdpResult auto_fdp(const head::Mesh& mesh, const std::filesystem::path& mesh_path,
                                     const AutoFdpOptions& options = {});

} // namespace facedrive::annotate

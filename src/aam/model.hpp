// A trained person-specific AAM: one independent model per pyramid level (shape model scaled to the
// level's reference frame, warp tables, appearance model, POIC update matrix), the relation between a
// Viola-Jones box and the mean shape for initialisation, and the settings it was trained with.
// Level 0 is the finest; level l's reference frame is 2^-l times level 0's.
#pragma once

#include "aam/appearance_model.hpp"
#include "aam/landmark_regressor.hpp"
#include "aam/poic_precompute.hpp"
#include "aam/shape_model.hpp"
#include "aam/warp_table.hpp"
#include "candide/refined_mesh.hpp"

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace facedrive::aam
{

struct AamLevel
{
    float frame_scale = 1; // reference frame size relative to level 0
    ShapeModel shape;      // s0 in this level's frame pixels
    WarpTable warp;
    AppearanceModel appearance;
    RowMajorMatrixXf update; // (4 + k) x M POIC update matrix R
};

// Mean similarity of s0 (level 0) relative to a face box: for a box (x, y, w, h) the initial shape is
// T(s0) with scale = scale_per_box_px * w, angle = angle_rad, translation = box centre + w * offset.
struct BoxToShape
{
    float scale_per_box_px = 0;
    float angle_rad = 0;
    float offset_x = 0; // in box widths, from the box centre
    float offset_y = 0;
    int samples = 0; // training images whose detection was used (0: guessed from the shapes' extent)

    [[nodiscard]] Similarity pose_for_box(const cv::Rect& box) const;
};

struct TrainingSettings
{
    std::string source;       // what it was trained from (directory or video path)
    std::string scheme;       // "cootes58", "ibug68" or "auto (dlib ibug68)"
    int sample_count = 0;     // training images / frames used
    float shape_variance = 0; // retained-variance thresholds asked for
    float appearance_variance = 0;
    int max_shape_modes = 0;
    int max_appearance_modes = 0;
    float model_width_px = 0; // width of s0 at level 0
    int level_count = 0;
};

// The landmark refinement applied after a fit (`track --refine`, aam/landmark_regressor.hpp): the
// regressor, trained on the annotated stills, moves the scheme's landmarks (regressor.columns() index the
// scheme's landmark_count points); points[i] is column i's landmark on the model's vertices, and `mesh`
// the triangles (all of the refined Candide mesh) whose smoothness spreads the landmarks' moves over it
// (candide::correction_map).
struct LandmarkRefinement
{
    LandmarkRegressor regressor;
    int landmark_count = 0;
    std::vector<candide::SurfacePoint> points; // one per regressor.columns() entry, in that order
    std::vector<std::array<int, 3>> mesh;
};

struct AamModel
{
    TrainingSettings settings;
    std::vector<AamLevel> levels;
    BoxToShape box_to_shape;
    // The first source_vertex_count vertices are the source mesh's (Candide-3: 113); the rest were added on
    // its edges where the landmark scheme has points (candide/refined_mesh.hpp), vertex
    // source_vertex_count + i at added_vertices[i].
    int source_vertex_count = 0;
    std::vector<candide::EdgeVertex> added_vertices;
    std::optional<LandmarkRefinement> refinement; // none: trained without (or a version 2 file)

    [[nodiscard]] int vertex_count() const
    {
        return levels.empty() ? 0 : levels.front().shape.vertex_count();
    }
};

} // namespace facedrive::aam

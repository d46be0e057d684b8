// Shape modes that reach expressions the training images do not show: a person-specific AAM trained on a
// dozen or so annotated stills has at most that many shape modes, spanned by the few expressions and
// poses it saw, and a new still's shape lies partly outside them. Each training image's Candide-3 fit
// (pose, shape and animation units) is moved by +-delta along every chosen unit, projected with the fit's
// own pose, and the image-plane change is added to that image's training shape (its correction onto the
// landmarks kept). Those shapes join the shape model only (aam::TrainingOptions::shape_only_samples), never
// the appearance model, so the modes also span the Candide-3 deformations around every training shape.
#pragma once

#include "candide/fit.hpp"
#include "candide/refined_mesh.hpp"

#include <Eigen/Core>
#include <filesystem>
#include <vector>

namespace facedrive::pipeline
{

struct UnitAugmentationOptions
{
    // Step along each unit in the unit's own value (Candide-3 model units); 0 leaves that kind out.
    double animation_delta = 0;
    double shape_delta = 0;
};

// Reads data/pipeline/unit_augmentation.json (or `path`); throws Error naming the file for a bad entry.
[[nodiscard]] UnitAugmentationOptions load_unit_augmentation_options(const std::filesystem::path& path = {});

// For fit i and training shape shapes[i] (on `mesh`: 2 x mesh.vertex_count()), one shape per chosen unit
// and sign: shapes[i] + extend(project(pose_i, g_i +- delta u) - project(pose_i, g_i)). The animation units
// are the action-unit vectors the fit frees by default (AUV*), the shape units all of Candide-3's.
[[nodiscard]] std::vector<Eigen::Matrix2Xf> unit_varied_shapes(const candide::Model& model,
                                                               const candide::RefinedMesh& mesh,
                                                               const std::vector<candide::FitResult>& fits,
                                                               const std::vector<Eigen::Matrix2Xf>& shapes,
                                                               const UnitAugmentationOptions& options);

} // namespace facedrive::pipeline

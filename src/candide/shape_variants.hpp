// Extra training shapes for a person-specific shape model trained on few images (issue 15): a fitted and
// corrected Candide-3 shape seen under small head rotations and with each action-unit vector pushed both
// ways, the image's own correction field carried along. The AAM's shape PCA then spans the 3D head's
// pose and expression directions that a handful of stills does not show, while the appearance model still
// comes only from real images.
#pragma once

#include "candide/deformation.hpp"
#include "candide/fit.hpp"

#include <Eigen/Core>
#include <vector>

namespace facedrive::candide
{

struct ShapeVariantOptions
{
    double rotation_rad = 0.1;   // yaw and pitch, each both ways
    double action_unit = 0.2;    // every AUV action-unit vector, both ways (model units)
};

// 2D shapes (2 x N): project(fit.pose + delta, shape(fit.sigma, fit.alpha + delta)) + (corrected -
// fit.shape_2d), for yaw and pitch +-rotation_rad and each AUV +-action_unit.
[[nodiscard]] std::vector<Eigen::Matrix2Xf> shape_variants(const Model& model, const Deformation& deformation,
                                                           const FitResult& fit, const Eigen::Matrix2Xf& corrected,
                                                           const ShapeVariantOptions& options = {});

} // namespace facedrive::candide

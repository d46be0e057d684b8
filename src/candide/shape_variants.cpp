#include "candide/shape_variants.hpp"

namespace facedrive::candide
{

std::vector<Eigen::Matrix2Xf> shape_variants(const Model& model, const Deformation& deformation,
                                             const FitResult& fit, const Eigen::Matrix2Xf& corrected,
                                             const ShapeVariantOptions& options)
{
    const Eigen::Matrix2Xf field = corrected - fit.shape_2d;
    std::vector<Eigen::Matrix2Xf> out;
    const Eigen::Matrix3Xd base = deformation.shape_3d(fit.shape_params, fit.animation_params);
    for (int axis = 0; axis < 2; ++axis) // pitch, yaw
    {
        for (const double sign : {-1.0, 1.0})
        {
            Pose pose = fit.pose;
            pose.rotation_rad(axis) += sign * options.rotation_rad;
            out.push_back(project(pose, base).cast<float>() + field);
        }
    }
    for (std::size_t u = 0; u < model.animation_units.size(); ++u)
    {
        if (!model.animation_units[u].label.starts_with("AUV"))
        {
            continue;
        }
        for (const double sign : {-1.0, 1.0})
        {
            Eigen::VectorXd alpha = fit.animation_params;
            alpha(static_cast<Eigen::Index>(u)) += sign * options.action_unit;
            out.push_back(project(fit.pose, deformation.shape_3d(fit.shape_params, alpha)).cast<float>() + field);
        }
    }
    return out;
}

} // namespace facedrive::candide

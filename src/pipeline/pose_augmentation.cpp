#include "pipeline/pose_augmentation.hpp"

#include "candide/pose.hpp"

#include <cmath>

namespace facedrive::pipeline
{

std::vector<Eigen::Matrix2Xf> turned_shapes(const std::vector<candide::FitResult>& fits,
                                            const PoseAugmentationOptions& options)
{
    std::vector<Eigen::Matrix2Xf> out;
    out.reserve(fits.size() * options.pitch_yaw_deg.size());
    for (const candide::FitResult& fit : fits)
    {
        const Eigen::Matrix3d fitted = candide::rotation_matrix(fit.pose.rotation_rad);
        const Eigen::Matrix3Xd points = fit.shape_3d.cast<double>();
        for (const Eigen::Vector2d& offset : options.pitch_yaw_deg)
        {
            // The head turned in the camera's frame about the model origin, then projected as the fit was.
            const Eigen::Matrix3d r =
                candide::mpeg4_head_rotation(Eigen::Vector3d(offset.x(), offset.y(), 0) * (M_PI / 180.0)) *
                fitted;
            const Eigen::Matrix3Xd turned = r * points;
            Eigen::Matrix2Xf shape(2, points.cols());
            for (Eigen::Index i = 0; i < points.cols(); ++i)
            {
                shape(0, i) =
                    static_cast<float>(fit.pose.translation_px.x() + fit.pose.scale_px * turned(0, i));
                shape(1, i) =
                    static_cast<float>(fit.pose.translation_px.y() - fit.pose.scale_px * turned(1, i));
            }
            out.push_back(std::move(shape));
        }
    }
    return out;
}

} // namespace facedrive::pipeline

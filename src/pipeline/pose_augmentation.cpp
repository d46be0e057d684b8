#include "pipeline/pose_augmentation.hpp"

#include "candide/face_depth.hpp"
#include "candide/pose.hpp"
#include "core/assets.hpp"
#include "core/error.hpp"
#include "core/json_file.hpp"
#include "mpeg4/rotation_faps.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

namespace facedrive::pipeline
{

PoseAugmentationOptions load_pose_augmentation_options(const std::filesystem::path& path)
{
    const std::filesystem::path file = path.empty() ? data_path("pipeline/pose_augmentation.json") : path;
    const nlohmann::json doc = read_json_file(file, "pose augmentation options");
    const auto offsets = doc.find("pitch_yaw_deg");
    if (offsets == doc.end() || !offsets->is_array() || offsets->empty())
    {
        throw Error(file.string() + ": \"pitch_yaw_deg\" must be a non-empty array of [pitch, yaw] pairs");
    }
    PoseAugmentationOptions options;
    for (std::size_t i = 0; i < offsets->size(); ++i)
    {
        const nlohmann::json& pair = (*offsets)[i];
        const bool valid = pair.is_array() && pair.size() == 2 && pair[0].is_number() &&
                           pair[1].is_number() && std::abs(pair[0].get<double>()) <= 90.0 &&
                           std::abs(pair[1].get<double>()) <= 90.0;
        if (!valid)
        {
            throw Error(file.string() + ": \"pitch_yaw_deg\" entry " + std::to_string(i) +
                        " must be [pitch, yaw] in degrees, each within [-90, 90]");
        }
        options.pitch_yaw_deg.emplace_back(pair[0].get<double>(), pair[1].get<double>());
    }
    if (const auto variance = doc.find("shape_variance"); variance != doc.end())
    {
        if (!variance->is_number() || variance->get<double>() < 0.5 || variance->get<double>() > 1.0)
        {
            throw Error(file.string() + ": \"shape_variance\" must be a number within [0.5, 1]");
        }
        options.shape_variance = variance->get<double>();
    }
    options.depth_scale = candide::load_face_depth_scale();
    return options;
}

std::vector<Eigen::Matrix2Xf> turned_shapes(const std::vector<candide::FitResult>& fits,
                                            const PoseAugmentationOptions& options)
{
    std::vector<Eigen::Matrix2Xf> out;
    out.reserve(fits.size() * options.pitch_yaw_deg.size());
    for (const candide::FitResult& fit : fits)
    {
        const Eigen::Matrix3d fitted = candide::rotation_matrix(fit.pose.rotation_rad);
        Eigen::Matrix3Xd points = fit.shape_3d.cast<double>();
        points.row(2) *= options.depth_scale;
        for (const Eigen::Vector2d& offset : options.pitch_yaw_deg)
        {
            // The head turned in the camera's frame about the model origin, then projected as the fit was.
            const Eigen::Matrix3d r =
                mpeg4::head_rotation(Eigen::Vector3d(offset.x(), offset.y(), 0) * (M_PI / 180.0)) * fitted;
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

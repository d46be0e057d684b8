#include "pipeline/unit_augmentation.hpp"

#include "candide/deformation.hpp"
#include "candide/pose.hpp"
#include "core/assets.hpp"
#include "core/error.hpp"
#include "core/json_file.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

namespace facedrive::pipeline
{
namespace
{

double read_delta(const nlohmann::json& doc, const char* key, const std::filesystem::path& file)
{
    const auto it = doc.find(key);
    if (it == doc.end() || !it->is_number() || it->get<double>() < 0 || it->get<double>() > 2)
    {
        throw Error(file.string() + ": \"" + key + "\" must be a number in [0, 2] (Candide-3 unit values)");
    }
    return it->get<double>();
}

// The image-plane change of the fitted face when column `column` of `basis` (3N rows) moves by `delta`.
Eigen::Matrix2Xf projected_step(const candide::FitResult& fit, const Eigen::MatrixXd& basis,
                                Eigen::Index column, double delta)
{
    const Eigen::Index n = fit.shape_3d.cols();
    const Eigen::Matrix3Xd step = Eigen::Map<const Eigen::Matrix3Xd>(basis.col(column).data(), 3, n) * delta;
    const Eigen::Matrix3d r = candide::rotation_matrix(fit.pose.rotation_rad);
    const Eigen::Matrix3Xd turned = r * step;
    Eigen::Matrix2Xf out(2, n);
    // Weak perspective (candide::project) without the translation: y points down in the image.
    out.row(0) = (fit.pose.scale_px * turned.row(0)).cast<float>();
    out.row(1) = (-fit.pose.scale_px * turned.row(1)).cast<float>();
    return out;
}

} // namespace

UnitAugmentationOptions load_unit_augmentation_options(const std::filesystem::path& path)
{
    const std::filesystem::path file = path.empty() ? data_path("pipeline/unit_augmentation.json") : path;
    const nlohmann::json doc = read_json_file(file, "unit augmentation options");
    UnitAugmentationOptions options;
    options.animation_delta = read_delta(doc, "animation_delta", file);
    options.shape_delta = read_delta(doc, "shape_delta", file);
    return options;
}

std::vector<Eigen::Matrix2Xf> unit_varied_shapes(const candide::Model& model,
                                                 const candide::RefinedMesh& mesh,
                                                 const std::vector<candide::FitResult>& fits,
                                                 const std::vector<Eigen::Matrix2Xf>& shapes,
                                                 const UnitAugmentationOptions& options)
{
    if (fits.size() != shapes.size())
    {
        throw Error("unit augmentation: " + std::to_string(fits.size()) + " fits for " +
                    std::to_string(shapes.size()) + " training shapes");
    }
    const candide::Deformation deformation(model);
    struct Step
    {
        const Eigen::MatrixXd* basis;
        Eigen::Index column;
        double delta;
    };
    std::vector<Step> steps;
    if (options.animation_delta > 0)
    {
        for (std::size_t u = 0; u < model.animation_units.size(); ++u)
        {
            if (model.animation_units[u].label.starts_with("AUV"))
            {
                steps.push_back(
                    {&deformation.animation_basis(), static_cast<Eigen::Index>(u), options.animation_delta});
            }
        }
    }
    if (options.shape_delta > 0)
    {
        for (std::size_t u = 0; u < model.shape_units.size(); ++u)
        {
            steps.push_back({&deformation.shape_basis(), static_cast<Eigen::Index>(u), options.shape_delta});
        }
    }
    std::vector<Eigen::Matrix2Xf> out;
    out.reserve(2 * steps.size() * fits.size());
    for (std::size_t i = 0; i < fits.size(); ++i)
    {
        if (shapes[i].cols() != mesh.vertex_count() || fits[i].shape_3d.cols() != mesh.base_vertex_count)
        {
            throw Error("unit augmentation: training shape " + std::to_string(i) +
                        " does not match the AAM mesh's vertex count");
        }
        for (const Step& step : steps)
        {
            const Eigen::Matrix2Xf change =
                mesh.extend(projected_step(fits[i], *step.basis, step.column, 1.0));
            if (change.squaredNorm() == 0)
            {
                continue;
            }
            out.push_back(shapes[i] + static_cast<float>(step.delta) * change);
            out.push_back(shapes[i] - static_cast<float>(step.delta) * change);
        }
    }
    return out;
}

} // namespace facedrive::pipeline

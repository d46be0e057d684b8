#include "candide/fit_output.hpp"

#include "core/atomic_output.hpp"
#include "core/error.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

namespace facedrive::candide
{
namespace
{

nlohmann::json units_json(const std::vector<Unit>& units, const Eigen::VectorXd& values)
{
    nlohmann::json out = nlohmann::json::array();
    for (std::size_t i = 0; i < units.size(); ++i)
    {
        const double v = values(static_cast<Eigen::Index>(i));
        if (v == 0.0)
        {
            continue; // not fitted
        }
        out.push_back({{"index", i}, {"label", units[i].label}, {"name", units[i].name}, {"value", v}});
    }
    return out;
}

template <typename Matrix>
nlohmann::json columns_json(const Matrix& m)
{
    nlohmann::json out = nlohmann::json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c)
    {
        nlohmann::json col = nlohmann::json::array();
        for (Eigen::Index r = 0; r < m.rows(); ++r)
        {
            col.push_back(m(r, c));
        }
        out.push_back(std::move(col));
    }
    return out;
}

} // namespace

void write_fit_json(const std::filesystem::path& path, const Model& model, const FdpMap& fdp_map,
                    const LandmarkScheme& scheme, const FitResult& result)
{
    nlohmann::json doc;
    doc["scheme"] = scheme.name;
    doc["rms_px"] = result.rms_px;
    doc["landmarks_used"] = result.landmarks_used;
    doc["iterations"] = result.iterations;
    doc["pose"] = {{"pitch_rad", result.pose.rotation_rad.x()},
                   {"yaw_rad", result.pose.rotation_rad.y()},
                   {"roll_rad", result.pose.rotation_rad.z()},
                   {"scale_px", result.pose.scale_px},
                   {"translation_px", {result.pose.translation_px.x(), result.pose.translation_px.y()}}};
    doc["shape_units"] = units_json(model.shape_units, result.shape_params);
    doc["animation_units"] = units_json(model.animation_units, result.animation_params);
    doc["vertices_2d_px"] = columns_json(result.shape_2d);
    doc["vertices_3d"] = columns_json(result.shape_3d);
    nlohmann::json fdps = nlohmann::json::object();
    for (const auto& [name, point] : fdp_map.points())
    {
        const Eigen::Vector2f p2 = point.on(result.shape_2d);
        const Eigen::Vector3f p3 = point.on(result.shape_3d);
        fdps[name] = {{"image_px", {p2.x(), p2.y()}}, {"model", {p3.x(), p3.y(), p3.z()}}};
    }
    doc["feature_points"] = std::move(fdps);
    write_file_atomically(path, [&](std::ostream& out) { out << doc.dump(1) << "\n"; });
}

void write_fit_overlay(const std::filesystem::path& out_path, const std::filesystem::path& image_path,
                       const Model& model, const LandmarkScheme& scheme, const Eigen::Matrix2Xf& landmarks,
                       const FitResult& result, const OverlayOptions& options)
{
    cv::Mat image = cv::imread(image_path.string(), cv::IMREAD_COLOR);
    if (image.empty())
    {
        throw Error(image_path.string() + ": cannot read the image");
    }
    OverlayOptions o = options;
    if (o.line_thickness <= 1 && image.cols > 1200)
    {
        o.line_thickness = 2; // visible on large photographs
    }
    draw_fit_overlay(image, model, result.shape_2d, scheme, landmarks, o);
    AtomicOutput output(out_path);
    if (!cv::imwrite(output.temp_path().string(), image))
    {
        throw Error(out_path.string() + ": cannot write the overlay image");
    }
    output.commit();
}

} // namespace facedrive::candide

#include "candide/face_depth.hpp"

#include "core/assets.hpp"
#include "core/error.hpp"
#include "core/json_file.hpp"

#include <nlohmann/json.hpp>

namespace facedrive::candide
{

double load_face_depth_scale(const std::filesystem::path& path)
{
    const std::filesystem::path file = path.empty() ? data_path("candide/face_depth.json") : path;
    const nlohmann::json doc = read_json_file(file, "face depth");
    return required_number_in_range(doc, "depth_scale", 0.5, 3.0, file);
}

Model deepened(const Model& model, double scale)
{
    Model out = model;
    const auto s = static_cast<float>(scale);
    out.vertices.row(2) *= s;
    for (auto& unit : out.shape_units)
    {
        unit.displacements.row(2) *= s;
    }
    return out;
}

} // namespace facedrive::candide

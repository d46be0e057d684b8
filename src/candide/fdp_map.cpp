#include "candide/fdp_map.hpp"

#include "candide/detail/json_io.hpp"
#include "candide/landmark_scheme.hpp"
#include "core/assets.hpp"
#include "core/error.hpp"
#include "core/json_file.hpp"
#include "mpeg4/fdp_table.hpp"

namespace facedrive::candide
{

const SurfacePoint* FdpMap::find(std::string_view fdp_name) const
{
    const auto it = points_.find(std::string(fdp_name));
    return it == points_.end() ? nullptr : &it->second;
}

std::optional<Eigen::Vector3f> FdpMap::position_3d(std::string_view fdp_name,
                                                   const Eigen::Matrix3Xf& shape) const
{
    const SurfacePoint* p = find(fdp_name);
    if (p == nullptr)
    {
        return std::nullopt;
    }
    return Eigen::Vector3f(p->on(shape));
}

std::optional<Eigen::Vector2f> FdpMap::position_2d(std::string_view fdp_name,
                                                   const Eigen::Matrix2Xf& shape) const
{
    const SurfacePoint* p = find(fdp_name);
    if (p == nullptr)
    {
        return std::nullopt;
    }
    return Eigen::Vector2f(p->on(shape));
}

mpeg4::FdpPositions FdpMap::positions(const Eigen::Matrix3Xf& shape) const
{
    mpeg4::FdpPositions out;
    for (const auto& [name, point] : points_)
    {
        out[name] = point.on(shape).cast<double>();
    }
    return out;
}

FdpMap load_fdp_map(const std::filesystem::path& path, int vertex_count)
{
    const nlohmann::json doc = read_json_file(path);
    if (!doc.contains("points") || !doc.at("points").is_array())
    {
        throw Error(path.string() + ": needs a \"points\" array");
    }
    std::map<std::string, SurfacePoint> points;
    std::size_t entry_index = 0;
    for (const auto& entry : doc.at("points"))
    {
        const std::string where = path.string() + ": points entry " + std::to_string(entry_index++);
        if (!entry.contains("fdp") || !entry.at("fdp").is_string())
        {
            throw Error(where + ": needs a string \"fdp\" (e.g. \"2.1\")");
        }
        const auto name = entry.at("fdp").get<std::string>();
        if (mpeg4::find_fdp(name) == nullptr)
        {
            throw Error(where + ": \"" + name + "\" is not an MPEG-4 feature point");
        }
        if (points.contains(name))
        {
            throw Error(where + ": feature point " + name + " is listed twice");
        }
        points.emplace(name, detail::read_surface_point(entry, vertex_count, where));
    }
    return FdpMap(std::move(points));
}

FdpMap load_default_fdp_map()
{
    return load_fdp_map(facedrive::data_path("candide/fdp_map.json"));
}

} // namespace facedrive::candide

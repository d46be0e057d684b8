#include "candide/landmark_scheme.hpp"

#include "candide/detail/json_io.hpp"
#include "core/assets.hpp"
#include "core/error.hpp"
#include "core/json_file.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace facedrive::candide
{

LandmarkScheme load_scheme_file(const std::filesystem::path& path, int vertex_count)
{
    const nlohmann::json doc = read_json_file(path);
    LandmarkScheme scheme;
    try
    {
        scheme.name = doc.at("scheme").get<std::string>();
        scheme.landmark_count = doc.at("landmark_count").get<int>();
    }
    catch (const nlohmann::json::exception& e)
    {
        throw Error(path.string() + ": needs \"scheme\" and \"landmark_count\": " + e.what());
    }
    if (scheme.landmark_count <= 0 || scheme.landmark_count > 10000)
    {
        throw Error(path.string() + ": landmark_count must be in 1..10000");
    }
    const auto n = static_cast<std::size_t>(scheme.landmark_count);
    scheme.points.assign(n, std::nullopt);
    scheme.notes.assign(n, "");
    scheme.weights.assign(n, 1.0f);
    std::vector<bool> seen(n, false);
    if (!doc.contains("landmarks") || !doc.at("landmarks").is_array())
    {
        throw Error(path.string() + ": needs a \"landmarks\" array");
    }
    std::size_t entry_index = 0;
    for (const auto& entry : doc.at("landmarks"))
    {
        const std::string where = path.string() + ": landmarks entry " + std::to_string(entry_index++);
        int index = -1;
        try
        {
            index = entry.at("index").get<int>();
        }
        catch (const nlohmann::json::exception& e)
        {
            throw Error(where + ": needs an integer \"index\": " + e.what());
        }
        if (index < 0 || index >= scheme.landmark_count)
        {
            throw Error(where + ": index " + std::to_string(index) + " is not in 0.." +
                        std::to_string(scheme.landmark_count - 1));
        }
        const auto i = static_cast<std::size_t>(index);
        if (seen[i])
        {
            throw Error(where + ": landmark " + std::to_string(index) + " is listed twice");
        }
        seen[i] = true;
        if (entry.contains("note") && entry.at("note").is_string())
        {
            scheme.notes[i] = entry.at("note").get<std::string>();
        }
        if (entry.value("unmapped", false))
        {
            continue;
        }
        scheme.points[i] = detail::read_surface_point(entry, vertex_count, where);
        if (entry.contains("weight"))
        {
            const double w = entry.at("weight").is_number() ? entry.at("weight").get<double>() : -1.0;
            if (!(w >= 0.0 && w <= 100.0))
            {
                throw Error(where + ": \"weight\" must be a number in 0..100");
            }
            scheme.weights[i] = static_cast<float>(w);
        }
    }
    return scheme;
}

LandmarkScheme load_scheme(std::string_view name)
{
    if (name != "ibug68" && name != "cootes58")
    {
        throw Error("unknown landmark scheme '" + std::string(name) + "' (expected ibug68 or cootes58)");
    }
    return load_scheme_file(data_path("landmarks/" + std::string(name) + "_to_candide.json"));
}

} // namespace facedrive::candide

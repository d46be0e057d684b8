#include "candide/landmark_scheme.hpp"

#include "candide/detail/json_io.hpp"
#include "core/assets.hpp"
#include "core/error.hpp"
#include "core/json_file.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

namespace facedrive::candide
{

namespace
{

// Optional "groups": [{"name", "first", "last"}] and "normaliser": [a, b].
void read_groups(const nlohmann::json& doc, const std::filesystem::path& path, LandmarkScheme& scheme)
{
    const auto in_range = [&](int i) { return i >= 0 && i < scheme.landmark_count; };
    try
    {
        if (doc.contains("groups"))
        {
            for (const auto& g : doc.at("groups"))
            {
                LandmarkGroup group{g.at("name").get<std::string>(), g.at("first").get<int>(),
                                    g.at("last").get<int>()};
                if (!in_range(group.first) || !in_range(group.last) || group.first > group.last)
                {
                    throw Error(path.string() + ": group '" + group.name +
                                "' is not a landmark range in 0.." +
                                std::to_string(scheme.landmark_count - 1));
                }
                scheme.groups.push_back(std::move(group));
            }
        }
        if (doc.contains("normaliser"))
        {
            const auto pair = doc.at("normaliser").get<std::vector<int>>();
            if (pair.size() != 2 || !in_range(pair[0]) || !in_range(pair[1]) || pair[0] == pair[1])
            {
                throw Error(path.string() + ": \"normaliser\" must be two different landmark indices");
            }
            scheme.normaliser = {pair[0], pair[1]};
        }
    }
    catch (const nlohmann::json::exception& e)
    {
        throw Error(path.string() + ": malformed \"groups\" or \"normaliser\": " + e.what());
    }
}

} // namespace

Eigen::Matrix2Xf landmarks_on(const Eigen::Matrix2Xf& shape, const LandmarkScheme& scheme)
{
    Eigen::Matrix2Xf out(2, scheme.landmark_count);
    for (int l = 0; l < scheme.landmark_count; ++l)
    {
        const auto& point = scheme.points[static_cast<std::size_t>(l)];
        out.col(l) = point ? Eigen::Vector2f(point->on(shape))
                           : Eigen::Vector2f::Constant(std::numeric_limits<float>::quiet_NaN());
    }
    return out;
}

LandmarkScheme load_scheme_file(const std::filesystem::path& path, int vertex_count)
{
    const nlohmann::json doc = read_json_file(path);
    LandmarkScheme scheme;
    try
    {
        scheme.name = doc.at("scheme").get<std::string>();
        scheme.landmark_count = doc.at("landmark_count").get<int>();
        scheme.refine_aam_mesh = doc.value("refine_aam_mesh", true);
    }
    catch (const nlohmann::json::exception& e)
    {
        throw Error(path.string() + ": needs \"scheme\" and \"landmark_count\" (and a boolean " +
                    "\"refine_aam_mesh\" if any): " + e.what());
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
    read_groups(doc, path, scheme);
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

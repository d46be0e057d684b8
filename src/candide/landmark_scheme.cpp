#include "candide/landmark_scheme.hpp"

#include "candide/detail/json_io.hpp"
#include "core/assets.hpp"
#include "core/error.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>


namespace facedrive::candide
{

LandmarkScheme load_scheme_file(const std::filesystem::path& path, int vertex_count)
{
    const nlohmann::json doc = detail::read_json_file(path);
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

Eigen::Matrix2Xf read_pts(const std::filesystem::path& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in)
    {
        throw Error(path.string() + ": cannot open the landmark file");
    }
    std::string line;
    std::size_t line_number = 0;
    long n_points = -1;
    bool in_block = false;
    std::vector<float> coords;
    bool closed = false;
    while (std::getline(in, line))
    {
        ++line_number;
        if (!line.empty() && line.back() == '\r')
        {
            line.pop_back();
        }
        const auto first = line.find_first_not_of(" \t");
        if (first == std::string::npos || line[first] == '#' || closed)
        {
            if (closed && first != std::string::npos)
            {
                throw Error(at_file_line(path, line_number, "unexpected text after '}'"));
            }
            continue;
        }
        const std::string_view text = std::string_view(line).substr(first);
        if (!in_block)
        {
            if (text.starts_with("version:"))
            {
                continue;
            }
            if (text.starts_with("n_points:"))
            {
                std::istringstream value(std::string(text.substr(9)));
                if (!(value >> n_points) || n_points < 0 || n_points > 100000)
                {
                    throw Error(
                        at_file_line(path, line_number, "expected 'n_points: N' with 0 <= N <= 100000"));
                }
                continue;
            }
            if (text.starts_with("{"))
            {
                if (n_points < 0)
                {
                    throw Error(at_file_line(path, line_number, "'{' before 'n_points: N'"));
                }
                in_block = true;
                continue;
            }
            throw Error(at_file_line(path, line_number, "expected 'version:', 'n_points:' or '{'"));
        }
        if (text.starts_with("}"))
        {
            closed = true;
            continue;
        }
        std::istringstream row{std::string(text)};
        double x = 0, y = 0;
        std::string rest;
        if (!(row >> x >> y) || (row >> rest) || !std::isfinite(x) || !std::isfinite(y))
        {
            throw Error(at_file_line(path, line_number, "expected a point 'x y'"));
        }
        if (static_cast<long>(coords.size() / 2) >= n_points)
        {
            throw Error(
                at_file_line(path, line_number, "more points than n_points = " + std::to_string(n_points)));
        }
        coords.push_back(static_cast<float>(x));
        coords.push_back(static_cast<float>(y));
    }
    if (!closed)
    {
        throw Error(at_file_line(path, line_number, "file ends before the closing '}'"));
    }
    if (static_cast<long>(coords.size() / 2) != n_points)
    {
        throw Error(path.string() + ": n_points is " + std::to_string(n_points) + " but " +
                    std::to_string(coords.size() / 2) + " points are listed");
    }
    return Eigen::Map<const Eigen::Matrix2Xf>(coords.data(), 2, n_points);
}

} // namespace facedrive::candide

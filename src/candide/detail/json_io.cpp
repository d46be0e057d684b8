#include "candide/detail/json_io.hpp"

#include "core/error.hpp"

#include <cmath>

namespace facedrive::candide::detail
{

SurfacePoint read_surface_point(const nlohmann::json& entry, int vertex_count, const std::string& where)
{
    SurfacePoint point;
    std::vector<int> ids;
    std::vector<double> weights;
    try
    {
        if (entry.contains("vertex"))
        {
            ids.push_back(entry.at("vertex").get<int>());
        }
        else if (entry.contains("vertices"))
        {
            ids = entry.at("vertices").get<std::vector<int>>();
        }
        else
        {
            throw Error(where + ": needs \"vertex\" or \"vertices\"");
        }
        if (entry.contains("weights"))
        {
            weights = entry.at("weights").get<std::vector<double>>();
        }
    }
    catch (const nlohmann::json::exception& e)
    {
        throw Error(where + ": " + e.what());
    }
    if (ids.empty() || static_cast<int>(ids.size()) > SurfacePoint::max_vertices)
    {
        throw Error(where + ": needs 1 to " + std::to_string(SurfacePoint::max_vertices) + " vertices");
    }
    if (weights.empty())
    {
        weights.assign(ids.size(), 1.0 / static_cast<double>(ids.size()));
    }
    if (weights.size() != ids.size())
    {
        throw Error(where + ": " + std::to_string(ids.size()) + " vertices but " +
                    std::to_string(weights.size()) + " weights");
    }
    double sum = 0;
    for (std::size_t i = 0; i < ids.size(); ++i)
    {
        if (ids[i] < 0 || ids[i] >= vertex_count)
        {
            throw Error(where + ": vertex " + std::to_string(ids[i]) + " is not in 0.." +
                        std::to_string(vertex_count - 1));
        }
        if (!std::isfinite(weights[i]) || weights[i] < -1e-9)
        {
            throw Error(where + ": weights must be finite and non-negative");
        }
        point.vertices[i] = ids[i];
        point.weights[i] = static_cast<float>(weights[i]);
        sum += weights[i];
    }
    if (std::abs(sum - 1.0) > 1e-3)
    {
        throw Error(where + ": weights sum to " + std::to_string(sum) + ", expected 1");
    }
    point.count = static_cast<int>(ids.size());
    return point;
}

} // namespace facedrive::candide::detail

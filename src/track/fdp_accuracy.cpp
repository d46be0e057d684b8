#include "track/fdp_accuracy.hpp"

#include "candide/landmark_scheme.hpp"
#include "core/assets.hpp"
#include "core/error.hpp"
#include "core/json_file.hpp"

#include <nlohmann/json.hpp>

namespace facedrive::track
{

FdpLandmarkTable load_fdp_landmark_table(const std::filesystem::path& path, const candide::FdpMap& fdp_map)
{
    const nlohmann::json j = read_json_file(path, "feature point table");
    FdpLandmarkTable table;
    try
    {
        table.scheme = j.at("scheme").get<std::string>();
        const auto& normaliser = j.at("normaliser");
        if (!normaliser.is_array() || normaliser.size() != 2)
        {
            throw Error(path.string() + ": \"normaliser\" must name two feature points");
        }
        table.normaliser_a = normaliser[0].get<std::string>();
        table.normaliser_b = normaliser[1].get<std::string>();
        std::size_t k = 0;
        for (const auto& entry : j.at("points"))
        {
            FdpLandmarkPair pair{entry.at("fdp").get<std::string>(), entry.at("landmark").get<int>()};
            if (fdp_map.find(pair.fdp) == nullptr)
            {
                throw Error(path.string() + ": entry " + std::to_string(k) + ": feature point " + pair.fdp +
                            " is not carried by the Candide-3 FDP map");
            }
            if (pair.landmark < 0)
            {
                throw Error(path.string() + ": entry " + std::to_string(k) + ": negative landmark index");
            }
            table.points.push_back(std::move(pair));
            ++k;
        }
    }
    catch (const nlohmann::json::exception& e)
    {
        throw Error(path.string() +
                    ": expected {\"scheme\", \"normaliser\": [a, b], \"points\": [{\"fdp\", "
                    "\"landmark\"}]}: " +
                    e.what());
    }
    const auto has = [&](const std::string& name)
    {
        return std::any_of(table.points.begin(), table.points.end(),
                           [&](const FdpLandmarkPair& p) { return p.fdp == name; });
    };
    if (!has(table.normaliser_a) || !has(table.normaliser_b))
    {
        throw Error(path.string() + ": the normaliser's feature points must be among the points");
    }
    return table;
}

FdpLandmarkTable load_scheme_fdp_table(std::string_view scheme, const candide::FdpMap& fdp_map)
{
    return load_fdp_landmark_table(facedrive::data_path("track/" + std::string(scheme) + "_fdp.json"),
                                   fdp_map);
}

FdpError fdp_error(const Eigen::Matrix2Xf& shape, const Eigen::Matrix2Xf& landmarks,
                   const FdpLandmarkTable& table, const candide::FdpMap& fdp_map)
{
    const auto landmark = [&](const std::string& fdp) -> Eigen::Vector2f
    {
        for (const auto& p : table.points)
        {
            if (p.fdp == fdp)
            {
                if (p.landmark >= landmarks.cols())
                {
                    throw Error("landmark " + std::to_string(p.landmark) + " for feature point " + fdp +
                                " is beyond the " + std::to_string(landmarks.cols()) + " landmarks given");
                }
                return landmarks.col(p.landmark);
            }
        }
        throw Error("feature point " + fdp + " is not in the " + table.scheme + " table");
    };
    FdpError error;
    error.reference_px = (landmark(table.normaliser_a) - landmark(table.normaliser_b)).norm();
    if (!(error.reference_px > 0))
    {
        throw Error("the reference distance " + table.normaliser_a + "-" + table.normaliser_b + " is zero");
    }
    for (const auto& p : table.points)
    {
        const auto fitted = fdp_map.position_2d(p.fdp, shape);
        const double e = (fitted.value() - landmark(p.fdp)).norm() / error.reference_px;
        error.per_point.push_back(e);
        error.mean += e;
        error.max = std::max(error.max, e);
    }
    error.mean /= static_cast<double>(std::max<std::size_t>(1, table.points.size()));
    return error;
}

} // namespace facedrive::track

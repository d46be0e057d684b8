#include "interop/take_calibration.hpp"

#include "core/atomic_output.hpp"
#include "core/error.hpp"
#include "core/json_file.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>

namespace facedrive::interop
{
namespace
{
using nlohmann::json;

// Linear-interpolated percentile (0..100) of unsorted values; 0 for none.
double percentile(std::vector<double> values, double p)
{
    if (values.empty())
    {
        return 0;
    }
    std::sort(values.begin(), values.end());
    const double x = p / 100.0 * static_cast<double>(values.size() - 1);
    const auto i = static_cast<std::size_t>(std::floor(x));
    const std::size_t j = std::min(i + 1, values.size() - 1);
    return values[i] + (x - static_cast<double>(i)) * (values[j] - values[i]);
}

double apply_channel(const ChannelCalibration& c, double value)
{
    const double d = value - c.rest;
    return d * (d >= 0 ? c.positive_gain : c.negative_gain);
}

std::size_t channel_count(CalibrationKind kind)
{
    return kind == CalibrationKind::Arkit ? arkit_shape_count : mpeg4::fap_count;
}

std::string channel_name(CalibrationKind kind, std::size_t i)
{
    return kind == CalibrationKind::Arkit ? std::string(arkit_shape_names()[i])
                                          : std::string(mpeg4::fap_table()[i].name);
}
} // namespace

TakeCalibration identity_calibration(CalibrationKind kind)
{
    return {kind, std::vector<ChannelCalibration>(channel_count(kind)), "identity"};
}

TakeCalibration calibrate_arkit_take(std::span<const ArkitFrame> frames, const CalibrationSettings& settings)
{
    TakeCalibration out = identity_calibration(CalibrationKind::Arkit);
    out.source = "auto";
    std::vector<double> values(frames.size());
    for (std::size_t k = 0; k < static_cast<std::size_t>(arkit_shape_count); ++k)
    {
        for (std::size_t f = 0; f < frames.size(); ++f)
        {
            values[f] = frames[f].weights[k];
        }
        ChannelCalibration& c = out.channels[k];
        c.rest = percentile(values, settings.arkit_rest_percentile);
        const double extent = percentile(values, settings.arkit_extent_percentile) - c.rest;
        c.positive_gain = 1.0 / std::max(extent, settings.arkit_min_extent);
        c.negative_gain = 0; // below rest is rest
    }
    return out;
}

TakeCalibration calibrate_fap_take(const mpeg4::FapSequence& sequence, const ArkitRetarget& retarget)
{
    const CalibrationSettings& settings = retarget.calibration();
    TakeCalibration out = identity_calibration(CalibrationKind::Fap);
    out.source = "auto";
    std::vector<double> positive, negative; // per frame that sends the FAP: its excursion on each side
    for (int i = 2; i < mpeg4::fap_count; ++i)
    {
        if (!retarget.driven_faps().test(static_cast<std::size_t>(i)))
        {
            continue;
        }
        positive.clear();
        negative.clear();
        for (const auto& frame : sequence.frames)
        {
            if (frame.mask.test(static_cast<std::size_t>(i)))
            {
                const double v = frame.values[static_cast<std::size_t>(i)];
                positive.push_back(std::max(v, 0.0));
                negative.push_back(std::max(-v, 0.0));
            }
        }
        auto gain = [&](const std::vector<double>& excursions, bool negative_side)
        {
            const double reference = retarget.largest_value(i, negative_side);
            if (reference <= 0 || excursions.empty())
            {
                return 1.0;
            }
            const double extent = percentile(excursions, settings.fap_extent_percentile);
            return reference / std::max(extent, settings.fap_min_extent_fraction * reference);
        };
        ChannelCalibration& c = out.channels[static_cast<std::size_t>(i)];
        c.positive_gain = gain(positive, false);
        c.negative_gain = gain(negative, true);
    }
    return out;
}

void apply_calibration(const TakeCalibration& calibration, ArkitFrame& frame)
{
    assert(calibration.kind == CalibrationKind::Arkit && calibration.channels.size() == arkit_shape_count);
    for (std::size_t k = 0; k < static_cast<std::size_t>(arkit_shape_count); ++k)
    {
        frame.weights[k] = static_cast<float>(
            std::clamp(apply_channel(calibration.channels[k], frame.weights[k]), 0.0, 1.0));
    }
}

void apply_calibration(const TakeCalibration& calibration, mpeg4::FapFrame& frame)
{
    assert(calibration.kind == CalibrationKind::Fap && calibration.channels.size() == mpeg4::fap_count);
    for (std::size_t i = 2; i < static_cast<std::size_t>(mpeg4::fap_count); ++i)
    {
        if (frame.mask.test(i))
        {
            frame.values[i] = apply_channel(calibration.channels[i], frame.values[i]);
        }
    }
}

void save_calibration(const std::filesystem::path& path, const TakeCalibration& calibration)
{
    json channels = json::array();
    for (std::size_t i = 0; i < calibration.channels.size(); ++i)
    {
        const ChannelCalibration& c = calibration.channels[i];
        channels.push_back({{"name", channel_name(calibration.kind, i)},
                            {"rest", c.rest},
                            {"positive_gain", c.positive_gain},
                            {"negative_gain", c.negative_gain}});
    }
    const json root = {{"format", "facedrive-arkit-calibration"},
                       {"version", 1},
                       {"kind", calibration.kind == CalibrationKind::Arkit ? "arkit" : "fap"},
                       {"source", calibration.source},
                       {"channels", channels}};
    write_file_atomically(path, [&](std::ostream& out) { out << root.dump(2) << '\n'; });
}

TakeCalibration load_calibration(const std::filesystem::path& path)
{
    const json root = read_json_file(path, "ARKit calibration");
    const std::string where = path.string();
    try
    {
        if (root.value("format", "") != "facedrive-arkit-calibration" || root.value("version", 0) != 1)
        {
            throw Error(where + ": not a facedrive ARKit calibration (format facedrive-arkit-calibration, "
                                "version 1)");
        }
        const std::string kind = root.at("kind").get<std::string>();
        if (kind != "arkit" && kind != "fap")
        {
            throw Error(where + ": kind must be 'arkit' or 'fap', got '" + kind + "'");
        }
        TakeCalibration out =
            identity_calibration(kind == "arkit" ? CalibrationKind::Arkit : CalibrationKind::Fap);
        out.source = root.value("source", "");
        std::vector<bool> seen(out.channels.size(), false);
        for (const json& c : root.at("channels"))
        {
            const std::string name = c.at("name").get<std::string>();
            std::optional<std::size_t> index;
            if (out.kind == CalibrationKind::Arkit)
            {
                if (const auto shape = find_arkit_shape(name))
                {
                    index = static_cast<std::size_t>(*shape);
                }
            }
            else if (const auto fap = mpeg4::find_fap(name))
            {
                index = static_cast<std::size_t>(fap->index());
            }
            if (!index || seen[*index])
            {
                throw Error(where + ": channel '" + name + "' is unknown or repeated");
            }
            seen[*index] = true;
            ChannelCalibration& ch = out.channels[*index];
            ch.rest = c.at("rest").get<double>();
            ch.positive_gain = c.at("positive_gain").get<double>();
            ch.negative_gain = c.at("negative_gain").get<double>();
            if (!std::isfinite(ch.rest) || !std::isfinite(ch.positive_gain) ||
                !std::isfinite(ch.negative_gain) || ch.positive_gain < 0 || ch.negative_gain < 0)
            {
                throw Error(where + ": channel '" + name + "': rest and gains must be finite, gains >= 0");
            }
        }
        return out;
    }
    catch (const nlohmann::json::exception& e)
    {
        throw Error(where + ": malformed calibration: " + e.what());
    }
}

} // namespace facedrive::interop

// The closed loop's analysis: readbacks of a played stream on the face model and the per-FAP table
// (roundtrip.hpp).
#include "pipeline/roundtrip.hpp"

#include "afm/blend.hpp"
#include "core/atomic_output.hpp"
#include "core/error.hpp"
#include "mpeg4/fapu.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <optional>
#include <sstream>

namespace facedrive::pipeline
{
namespace
{

mpeg4::FapuSet fapu_of(const afm::FaceModel& model)
{
    auto get = [&](const char* key) { return model.fapu.count(key) != 0 ? model.fapu.at(key) : 0.0; };
    return {get("IRISD0"), get("ES0"), get("ENS0"), get("MNS0"), get("MW0")};
}

bool is_rigid(int fap)
{
    return (fap >= 23 && fap <= 26) || (fap >= 48 && fap <= 50);
}

bool model_has_rig(const afm::FaceModel& model, int fap)
{
    if (fap >= 48)
    {
        return true; // the head rotates about its pivot
    }
    return !model.left_eye.vertices.empty() || !model.right_eye.vertices.empty();
}

// FAP number -> the model vertex at its feature point (none: no direction, or the model lacks the point).
std::vector<std::optional<Eigen::Index>> feature_vertices(const afm::FaceModel& model)
{
    std::vector<std::optional<Eigen::Index>> vertices(mpeg4::fap_count + 1);
    for (int fap = 3; fap <= mpeg4::fap_count; ++fap)
    {
        const auto& info = mpeg4::fap_info(mpeg4::FapId{fap});
        const auto point = model.fdp_positions.find(std::string(info.feature_point));
        if (info.is_rotation || info.direction.isZero() || point == model.fdp_positions.end() ||
            model.neutral.positions.cols() == 0)
        {
            continue;
        }
        Eigen::Index nearest = 0;
        (model.neutral.positions.colwise() - point->second).colwise().squaredNorm().minCoeff(&nearest);
        vertices[static_cast<std::size_t>(fap)] = nearest;
    }
    return vertices;
}

std::string number(double value, int digits)
{
    if (std::isnan(value))
    {
        return "-";
    }
    std::ostringstream out;
    out << std::fixed << std::setprecision(digits) << value;
    return out.str();
}

} // namespace

mpeg4::FapSequence fap_values_shown(const afm::FaceModel& model, const mpeg4::FapSequence& stream,
                                    ReadbackPlane plane, int only_fap)
{
    const auto fapu = fapu_of(model);
    const auto vertices = feature_vertices(model);
    afm::FapBlender blender(model);
    afm::FramePose pose;
    Eigen::Matrix3Xf positions;
    mpeg4::FapSequence shown;
    shown.name = stream.name + " shown";
    shown.frame_rate = stream.frame_rate;
    shown.frames.reserve(stream.frames.size());
    mpeg4::FapFrame alone;
    for (const auto& frame : stream.frames)
    {
        if (only_fap > 0)
        {
            alone = mpeg4::FapFrame{};
            alone.frame_number = frame.frame_number;
            if (frame.has(mpeg4::FapId{only_fap}))
            {
                alone.set(mpeg4::FapId{only_fap}, frame.value(mpeg4::FapId{only_fap}));
            }
        }
        const auto& played = only_fap > 0 ? alone : frame;
        blender.pose(played, pose);
        blender.apply_local(pose, positions);
        mpeg4::FapFrame out;
        out.frame_number = frame.frame_number;
        for (int fap = 3; fap <= mpeg4::fap_count; ++fap)
        {
            const mpeg4::FapId id{fap};
            if (!frame.has(id) || (only_fap > 0 && fap != only_fap))
            {
                continue;
            }
            if (is_rigid(fap))
            {
                if (model_has_rig(model, fap))
                {
                    out.set(id, played.value(id));
                }
                continue;
            }
            const auto& vertex = vertices[static_cast<std::size_t>(fap)];
            if (!vertex)
            {
                continue;
            }
            Eigen::Vector3d d =
                (positions.col(*vertex) - model.neutral.positions.col(*vertex)).cast<double>();
            if (plane == ReadbackPlane::Image)
            {
                d.z() = 0;
            }
            out.set(id, mpeg4::fap_value_from_displacement(id, d, fapu));
        }
        shown.frames.push_back(out);
    }
    return shown;
}

RoundtripResult analyse_roundtrip(const afm::FaceModel& model, const mpeg4::FapSequence& played,
                                  const mpeg4::FapSequence& tracked, const RoundtripOptions& options)
{
    RoundtripResult result;
    result.stream = played.name;
    result.played_frames = static_cast<int>(played.frames.size());
    result.tracked_frames = static_cast<int>(tracked.frames.size());
    const auto target = mpeg4::compare_fap_sequences(
        played, fap_values_shown(model, played, ReadbackPlane::Volume), options.comparison);
    const auto image = mpeg4::compare_fap_sequences(
        played, fap_values_shown(model, played, ReadbackPlane::Image), options.comparison);
    const auto camera = mpeg4::compare_fap_sequences(played, tracked, options.comparison);
    // The three lists hold the same FAPs (those the played stream varies), in the same order.
    for (std::size_t k = 0; k < target.size(); ++k)
    {
        RoundtripRow row;
        row.fap = target[k].fap;
        const auto alone = mpeg4::compare_fap_sequences(
            played, fap_values_shown(model, played, ReadbackPlane::Volume, row.fap), options.comparison);
        const auto own = std::find_if(alone.begin(), alone.end(),
                                      [&](const mpeg4::FapAgreement& a) { return a.fap == row.fap; });
        row.alone = own != alone.end() ? *own : target[k];
        row.target = target[k];
        row.image = image[k];
        row.tracked = camera[k];
        row.moves = target[k].reference_std >= options.moving_std;
        row.has_target =
            is_rigid(row.fap) ? model_has_rig(model, row.fap) : (model.find_target(row.fap, 1.0) >= 0);
        result.rows.push_back(row);
    }
    return result;
}

std::string where_lost(const RoundtripRow& row)
{
    constexpr double good = 0.8, drop = 0.15;
    auto r = [](const mpeg4::FapAgreement& a) { return std::isnan(a.r) ? 0.0 : a.r; };
    if (!row.has_target)
    {
        return "no target";
    }
    if (r(row.tracked) >= good)
    {
        return "ok";
    }
    if (r(row.alone) < good)
    {
        return "target";
    }
    if (r(row.target) < good)
    {
        return "cross-talk";
    }
    if (r(row.image) < r(row.target) - drop)
    {
        return "not visible";
    }
    return "render/track/encode";
}

std::string roundtrip_table(const std::vector<RoundtripResult>& results)
{
    std::ostringstream out;
    out << "| stream | FAP | name | played std | moves | alone r | target r | image r | tracked r | lag | "
           "gain | lost "
           "at |\n"
           "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& result : results)
    {
        for (const auto& row : result.rows)
        {
            out << "| " << result.stream << " | " << row.fap << " | "
                << mpeg4::fap_info(mpeg4::FapId{row.fap}).name << " | " << number(row.target.reference_std, 0)
                << " | " << (row.moves ? "yes" : "no") << " | " << number(row.alone.r, 2) << " | "
                << number(row.target.r, 2) << " | " << number(row.image.r, 2) << " | "
                << number(row.tracked.r, 2) << " | " << row.tracked.lag << " | "
                << number(row.tracked.gain, 2) << " | " << where_lost(row) << " |\n";
        }
    }
    return out.str();
}

void write_roundtrip_csv(const std::filesystem::path& csv, const std::vector<RoundtripResult>& results)
{
    write_file_atomically(
        csv,
        [&](std::ostream& out)
        {
            out << "stream,fap,name,played_std,moves,has_target,alone_r,alone_gain,target_r,target_gain,"
                   "image_r,image_gain,"
                   "tracked_r,tracked_r_lag0,tracked_lag,tracked_gain,tracked_std,lost_at\n";
            for (const auto& result : results)
            {
                for (const auto& row : result.rows)
                {
                    out << result.stream << ',' << row.fap << ','
                        << mpeg4::fap_info(mpeg4::FapId{row.fap}).name << ','
                        << number(row.target.reference_std, 2) << ',' << row.moves << ',' << row.has_target
                        << ',' << number(row.alone.r, 4) << ',' << number(row.alone.gain, 4) << ','
                        << number(row.target.r, 4) << ',' << number(row.target.gain, 4) << ','
                        << number(row.image.r, 4) << ',' << number(row.image.gain, 4) << ','
                        << number(row.tracked.r, 4) << ',' << number(row.tracked.r_at_zero_lag, 4) << ','
                        << row.tracked.lag << ',' << number(row.tracked.gain, 4) << ','
                        << number(row.tracked.measured_std, 2) << ',' << where_lost(row) << '\n';
                }
            }
        });
}

} // namespace facedrive::pipeline

#include "interop/stream_conversion.hpp"

#include "core/error.hpp"
#include "mpeg4/fap_file.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <sstream>

namespace facedrive::interop
{
namespace
{
constexpr const char* start_key = " live_link_start_s ";
constexpr const char* rate_key = " live_link_timecode_rate ";

std::optional<double> comment_value(const mpeg4::FapSequence& sequence, const std::string& key)
{
    for (const std::string& c : sequence.comments)
    {
        if (c.rfind(key, 0) == 0)
        {
            try
            {
                return std::stod(c.substr(key.size()));
            }
            catch (const std::exception&)
            {
                return std::nullopt;
            }
        }
    }
    return std::nullopt;
}

std::string extension(const std::filesystem::path& p)
{
    std::string e = p.extension().string();
    std::transform(e.begin(), e.end(), e.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return e;
}
} // namespace

TakeCalibration choose_calibration(const ConversionOptions& options, CalibrationKind kind,
                                   const std::function<TakeCalibration()>& automatic)
{
    TakeCalibration calibration;
    if (options.calibration.empty() || options.calibration == "none")
    {
        calibration = identity_calibration(kind);
    }
    else if (options.calibration == "auto")
    {
        calibration = automatic();
    }
    else
    {
        calibration = load_calibration(options.calibration);
        if (calibration.kind != kind)
        {
            throw Error(options.calibration + ": a calibration of " +
                        (calibration.kind == CalibrationKind::Arkit ? "ARKit weights" : "FAPs") +
                        ", this conversion needs one of " +
                        (kind == CalibrationKind::Arkit ? "ARKit weights" : "FAPs"));
        }
    }
    if (options.save_calibration)
    {
        save_calibration(*options.save_calibration, calibration);
    }
    return calibration;
}

LiveLinkTake faps_to_live_link(const mpeg4::FapSequence& sequence, const ArkitRetarget& retarget,
                               const ConversionOptions& options)
{
    const TakeCalibration calibration = choose_calibration(
        options, CalibrationKind::Fap, [&] { return calibrate_fap_take(sequence, retarget); });
    LiveLinkTake take;
    take.frame_rate = sequence.frame_rate > 0 ? sequence.frame_rate : 25;
    take.timecode_rate = comment_value(sequence, rate_key).value_or(60);
    const double start = std::max(0.0, comment_value(sequence, start_key).value_or(0));
    ArkitSolver solver(retarget);
    mpeg4::FapFrame calibrated;
    take.frames.resize(sequence.frames.size());
    for (std::size_t k = 0; k < sequence.frames.size(); ++k)
    {
        calibrated = sequence.frames[k];
        apply_calibration(calibration, calibrated);
        solver.solve(calibrated, take.frames[k]);
        take.times_s.push_back(start + static_cast<double>(k) / take.frame_rate);
    }
    return take;
}

mpeg4::FapSequence live_link_to_faps(const LiveLinkTake& take, const ArkitRetarget& retarget,
                                     const ConversionOptions& options, const std::string& name)
{
    const TakeCalibration calibration =
        choose_calibration(options, CalibrationKind::Arkit,
                           [&] { return calibrate_arkit_take(take.frames, retarget.calibration()); });
    mpeg4::FapSequence sequence;
    sequence.name = name;
    sequence.frame_rate = take.frame_rate;
    if (!take.times_s.empty())
    {
        char line[96];
        std::snprintf(line, sizeof line, "%s%.9f", start_key, take.times_s.front());
        sequence.comments.push_back(line);
        std::snprintf(line, sizeof line, "%s%g", rate_key, take.timecode_rate);
        sequence.comments.push_back(line);
    }
    sequence.frames.resize(take.frames.size());
    for (std::size_t k = 0; k < take.frames.size(); ++k)
    {
        ArkitFrame frame = take.frames[k];
        apply_calibration(calibration, frame);
        retarget.to_faps(frame, sequence.frames[k]);
        sequence.frames[k].frame_number = static_cast<int>(k);
    }
    return sequence;
}

void convert_file(const std::filesystem::path& in, const std::filesystem::path& out,
                  const ArkitRetarget& retarget, const ConversionOptions& options)
{
    const std::string from = extension(in), to = extension(out);
    if (from == ".fap" && to == ".csv")
    {
        write_live_link_csv(out, faps_to_live_link(mpeg4::read_fap_file(in).sequence, retarget, options));
    }
    else if (from == ".csv" && to == ".fap")
    {
        mpeg4::FapSequence sequence =
            live_link_to_faps(read_live_link_csv(in), retarget, options, in.stem().string());
        sequence.comments.insert(sequence.comments.begin(), " facedrive convert " + in.filename().string());
        mpeg4::write_fap_file(out, sequence);
    }
    else
    {
        throw Error("convert: expected IN.fap OUT.csv (to Live Link Face) or IN.csv OUT.fap (from Live Link "
                    "Face), got '" +
                    in.string() + "' -> '" + out.string() + "'");
    }
}

} // namespace facedrive::interop

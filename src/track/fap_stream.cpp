#include "track/fap_stream.hpp"

#include "core/error.hpp"
#include "track/fap_encoder.hpp"
#include "track/gaze_encoder.hpp"

#include <algorithm>
#include <charconv>

namespace facedrive::track
{
namespace
{
bool usable(const RecordedFrame& f)
{
    return f.status != FrameStatus::Lost && f.shape.cols() > 0;
}

bool is_frame_number(const std::string& neutral)
{
    return !neutral.empty() && neutral.find_first_not_of("0123456789") == std::string::npos;
}

const RecordedFrame& neutral_frame(const std::vector<RecordedFrame>& frames, const std::string& neutral)
{
    int number = -1;
    const auto [end, ec] = std::from_chars(neutral.data(), neutral.data() + neutral.size(), number);
    if (ec != std::errc() || end != neutral.data() + neutral.size() || number < 0)
    {
        throw Error("--neutral " + neutral + ": expected 'auto', 'mean' or a frame number");
    }
    for (const auto& f : frames)
    {
        if (f.index == number)
        {
            if (!usable(f))
            {
                throw Error("--neutral " + neutral + ": frame " + neutral +
                            " was lost; choose a tracked frame");
            }
            return f;
        }
    }
    throw Error("--neutral " + neutral + ": there is no frame " + neutral + " (the input has " +
                std::to_string(frames.size()) + ")");
}
// FAPs 23-26 on every frame of `sequence` (index-aligned with `frames`) from the recorded irises.
void add_gaze(mpeg4::FapSequence& sequence, const std::vector<RecordedFrame>& frames,
              const std::vector<candide::Pose>& poses, const candide::FdpMap& fdp_map,
              const Eigen::Matrix3Xf& neutral)
{
    GazeEncoder gaze(fdp_map, neutral, load_gaze_options());
    std::vector<IrisPair> irises;
    std::vector<candide::Pose> calibration_poses;
    for (std::size_t k = 0; k < frames.size(); ++k)
    {
        if (usable(frames[k]) && frames[k].has_irises)
        {
            irises.push_back(frames[k].irises);
            calibration_poses.push_back(poses[k]);
        }
    }
    gaze.calibrate(irises, calibration_poses);
    // Lost frames and frames without irises count as closed. A blink also holds the frame before and
    // after it: the lids of the tracked shape lag the real ones by about a frame, and a lid half over the
    // iris pulls its estimate down.
    const IrisPair none{};
    const auto observed = [&](std::size_t k) -> const IrisPair&
    { return usable(frames[k]) && frames[k].has_irises ? frames[k].irises : none; };
    std::vector<std::array<bool, 2>> closed(frames.size());
    for (std::size_t k = 0; k < frames.size(); ++k)
    {
        const auto seen = gaze.gazes(observed(k), poses[k]);
        closed[k] = {!seen[0].has_value(), !seen[1].has_value()};
    }
    std::size_t held_eye_frames = 0;
    for (std::size_t k = 0; k < frames.size(); ++k)
    {
        std::array<bool, 2> hold{};
        for (std::size_t e = 0; e < 2; ++e)
        {
            hold[e] =
                closed[k][e] || (k > 0 && closed[k - 1][e]) || (k + 1 < frames.size() && closed[k + 1][e]);
        }
        held_eye_frames +=
            static_cast<std::size_t>(gaze.encode(observed(k), poses[k], sequence.frames[k], hold));
    }
    sequence.comments.push_back("gaze (FAPs 23-26): iris tracking; " + std::to_string(held_eye_frames) +
                                " eye-frames held the last gaze (eye closed, blinking or not found)");
}

} // namespace

void check_neutral_option(const std::string& neutral)
{
    if (neutral != "auto" && !neutral.empty() && neutral != "mean" && !is_frame_number(neutral))
    {
        throw Error("--neutral " + neutral + ": expected 'auto', 'mean' or a frame number");
    }
}

std::string frame_ranges(const std::vector<int>& frames)
{
    std::string out;
    for (std::size_t i = 0; i < frames.size();)
    {
        std::size_t j = i;
        while (j + 1 < frames.size() && frames[j + 1] == frames[j] + 1)
        {
            ++j;
        }
        out += (out.empty() ? "" : ", ") + std::to_string(frames[i]);
        if (j > i)
        {
            out += "-" + std::to_string(frames[j]);
        }
        i = j + 1;
    }
    return out;
}

mpeg4::FapSequence encode_fap_stream(const std::vector<RecordedFrame>& frames, const candide::Model& model,
                                     const candide::FdpMap& fdp_map, const FapStreamOptions& options)
{
    FapEncoderOptions encoder_options = load_fap_encoder_options();
    encoder_options.frame_rate = options.frame_rate;
    FapEncoder encoder(model, fdp_map, encoder_options);
    mpeg4::FapSequence sequence;
    sequence.name = options.name;
    sequence.frame_rate = options.frame_rate;
    sequence.comments = options.comments;
    check_neutral_option(options.neutral);
    if (options.neutral == "mean")
    {
        sequence.comments.push_back("neutral: the Candide-3 mean shape");
    }
    else if (options.neutral == "auto" || options.neutral.empty())
    {
        std::vector<Eigen::Matrix2Xf> shapes;
        for (const auto& f : frames)
        {
            if (usable(f))
            {
                shapes.push_back(f.shape);
            }
        }
        if (shapes.empty())
        {
            throw Error("--neutral auto: no frame was tracked, so there is no neutral face to estimate");
        }
        const SequenceNeutralSummary summary =
            encoder.set_neutral_from_sequence(shapes, load_sequence_neutral_options());
        sequence.comments.push_back(
            "neutral: auto, the median pose-free face of " + std::to_string(summary.frames) +
            " tracked frames; mouth and jaw from the " + std::to_string(summary.closed_mouth_frames) +
            " frames with the most closed mouth");
    }
    else
    {
        const RecordedFrame& neutral = neutral_frame(frames, options.neutral);
        encoder.set_neutral(neutral.shape);
        sequence.comments.push_back("neutral: frame " + std::to_string(neutral.index));
    }

    mpeg4::FapFrame held;
    for (int fap = 3; fap <= mpeg4::fap_count; ++fap)
    {
        held.mask.set(static_cast<std::size_t>(fap - 1),
                      encoder.observable_faps().test(static_cast<std::size_t>(fap - 1)));
    }
    std::vector<int> lost;
    sequence.frames.reserve(frames.size());
    std::vector<candide::Pose> poses(frames.size());
    for (std::size_t k = 0; k < frames.size(); ++k)
    {
        const auto& f = frames[k];
        if (!usable(f))
        {
            lost.push_back(f.index);
            held.frame_number = f.index;
            sequence.frames.push_back(held);
            continue;
        }
        held = encoder.encode(f.shape, f.index);
        poses[k] = encoder.last_head_pose();
        sequence.frames.push_back(held);
    }
    if (options.gaze && std::any_of(frames.begin(), frames.end(), [](const auto& f) { return f.has_irises; }))
    {
        add_gaze(sequence, frames, poses, fdp_map, encoder.neutral_shape());
    }
    if (!lost.empty())
    {
        sequence.comments.push_back("lost frames hold the previous values (no face tracked): " +
                                    frame_ranges(lost));
    }
    return sequence;
}

} // namespace facedrive::track

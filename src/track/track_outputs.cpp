#include "track/track_outputs.hpp"

#include "track/frame_prefetch.hpp"

#include <chrono>

namespace facedrive::track
{

TrackOutputs::TrackOutputs(const TrackOutputOptions& options, const candide::Model& model,
                           const candide::FdpMap* fdp, ShapeSequenceSink sequence_sink)
    : options_(options), sink_(std::move(sequence_sink)), filter_(options.smoothing)
{
    if (options_.points)
    {
        points_ = std::make_unique<PointsWriter>(*options_.points, fdp);
    }
    if (options_.overlay)
    {
        overlay_ = std::make_unique<OverlayVideoWriter>(*options_.overlay, options_.frame_rate, model);
    }
    if (options_.irises && fdp != nullptr)
    {
        eyes_ = std::make_unique<EyeTracker>(*fdp, load_iris_locator_options());
    }
}

void TrackOutputs::write(const Frame& frame, const TrackedFrame& tracked)
{
    const TrackedFrame* out = &tracked;
    if (options_.smooth)
    {
        if (tracked.status == FrameStatus::Lost || tracked.status == FrameStatus::Redetected)
        {
            filter_.reset(); // never blend across a loss or a jump to a new detection
        }
        smoothed_ = tracked;
        if (smoothed_.shape.size() > 0)
        {
            const double t = frame.time_s.value_or(frame.index / options_.frame_rate);
            filter_.filter(Eigen::Map<Eigen::ArrayXf>(smoothed_.shape.data(), smoothed_.shape.size()), t);
        }
        out = &smoothed_;
    }
    const IrisPair* irises = nullptr;
    if (eyes_)
    {
        irises = &eyes_->process(frame.gray_f32, out->shape); // a lost frame has no shape: none found
    }
    if (points_)
    {
        points_->write(frame, *out, irises);
    }
    if (overlay_)
    {
        overlay_->write(frame, *out, irises);
    }
    if (sink_)
    {
        recorded_.push_back({frame.index, out->status, out->quality, out->shape,
                             irises ? *irises : IrisPair{}, irises != nullptr});
    }
}

void TrackOutputs::commit()
{
    if (sink_)
    {
        sink_(recorded_, options_.frame_rate);
    }
    if (overlay_)
    {
        overlay_->commit();
    }
    if (points_)
    {
        points_->commit();
    }
}

TrackRunSummary track_frames(FrameSource& source, const TrackStep& step, TrackOutputs& outputs,
                             std::size_t max_frames, const ProgressCallback& progress)
{
    using clock = std::chrono::steady_clock;
    TrackRunSummary summary;
    const auto start = clock::now();
    std::size_t total = source.frame_count_hint();
    if (max_frames > 0 && (total == 0 || total > max_frames))
    {
        total = max_frames;
    }
    bool previous_lost = false;
    std::size_t iterations = 0;
    FramePrefetcher frames(source, max_frames); // decoding on its own thread, a few frames ahead
    while (const Frame* next = frames.next())
    {
        const Frame& frame = *next;
        const auto t0 = clock::now();
        const TrackedFrame& tracked = step(frame);
        summary.tracker_seconds += std::chrono::duration<double>(clock::now() - t0).count();
        iterations += static_cast<std::size_t>(tracked.iterations);
        switch (tracked.status)
        {
        case FrameStatus::Tracked:
            ++summary.tracked;
            break;
        case FrameStatus::Redetected:
            ++summary.redetected;
            break;
        case FrameStatus::Lost:
            ++summary.lost;
            break;
        }
        const bool lost = tracked.status == FrameStatus::Lost;
        summary.lost_episodes += lost && !previous_lost ? 1 : 0;
        previous_lost = lost;
        outputs.write(frame, tracked);
        ++summary.frames;
        report_progress(progress, "track", summary.frames, std::max(total, summary.frames));
    }
    frames.stop();
    summary.missing_frames = source.missing_frames();
    summary.ended_early = source.ended_early();
    summary.announced_frames = source.frame_count_hint();
    outputs.commit();
    summary.seconds = std::chrono::duration<double>(clock::now() - start).count();
    summary.mean_iterations = summary.frames > 0 ? static_cast<double>(iterations) / summary.frames : 0;
    return summary;
}

} // namespace facedrive::track

// What a tracking run writes, frame by frame: the JSONL points, the overlay video and the shapes kept for
// the FAP stream (encoded at the end, since an automatic neutral frame needs the whole sequence); with
// optional One Euro smoothing of the vertices before any of them. Plus the frame loop that feeds them.
#pragma once

#include "candide/fdp_map.hpp"
#include "candide/model.hpp"
#include "core/progress.hpp"
#include "track/eye_tracker.hpp"
#include "track/frame_source.hpp"
#include "track/one_euro_filter.hpp"
#include "track/overlay_video.hpp"
#include "track/points_jsonl.hpp"
#include "track/track_run.hpp"
#include "track/tracker.hpp"

#include <functional>
#include <memory>
#include <optional>
#include <vector>

namespace facedrive::track
{

struct RecordedFrame
{
    int index = 0;
    FrameStatus status = FrameStatus::Lost;
    double quality = 0;
    Eigen::Matrix2Xf shape; // empty when lost
    IrisPair irises{};      // the eye stage's irises (when it ran: has_irises)
    bool has_irises = false;
};

// Receives every frame's (smoothed) shape when the outputs are committed, e.g. to encode FAPs.
using ShapeSequenceSink = std::function<void(const std::vector<RecordedFrame>& frames, double frame_rate)>;

struct TrackOutputOptions
{
    std::optional<std::filesystem::path> points; // no JSONL when empty
    std::optional<std::filesystem::path> overlay;
    double frame_rate = 25; // of the overlay video and the sequence sink
    bool smooth = false;
    OneEuroOptions smoothing;
    bool irises = true; // run the eye stage (eye_tracker.hpp) on the tracked shape (needs the FDP map)
};

class TrackOutputs
{
public:
    // `fdp` may be null (then no FDPs and no irises); `sequence_sink` may be empty (nothing recorded).
    TrackOutputs(const TrackOutputOptions& options, const candide::Model& model, const candide::FdpMap* fdp,
                 ShapeSequenceSink sequence_sink = {});

    void write(const Frame& frame, const TrackedFrame& tracked);
    // Hands the recorded sequence to the sink, then renames every output onto its target.
    void commit();

private:
    TrackOutputOptions options_;
    std::unique_ptr<PointsWriter> points_;
    std::unique_ptr<OverlayVideoWriter> overlay_;
    ShapeSequenceSink sink_;
    std::vector<RecordedFrame> recorded_;
    OneEuroFilter filter_;
    TrackedFrame smoothed_;
    std::unique_ptr<EyeTracker> eyes_;
};

// The tracker's per-frame step (a Tracker::process bound to its fitter and detector).
using TrackStep = std::function<const TrackedFrame&(const Frame& frame)>;

// Reads every frame (up to max_frames, 0 = all; decoded ahead on a second thread, frame_prefetch.hpp),
// tracks it, writes it, reports progress ("track") and commits the outputs. Returns the counts and timings.
TrackRunSummary track_frames(FrameSource& source, const TrackStep& step, TrackOutputs& outputs,
                             std::size_t max_frames = 0, const ProgressCallback& progress = {});

} // namespace facedrive::track

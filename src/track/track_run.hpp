// One `facedrive track` run: frames from a source (frame_source.hpp) through the tracker (tracker.hpp,
// driving the AAM POIC fitter) into the outputs the caller asks for: the JSONL point file
// (docs/track-jsonl.md), an overlay video, an MPEG-4 .fap stream (fap_encoder.hpp) and/or a sink for the
// encoded FAP sequence (e.g. app's Live Link CSV). All outputs are atomic.
#pragma once

#include "aam/model.hpp"
#include "candide/fdp_map.hpp"
#include "candide/model.hpp"
#include "core/progress.hpp"
#include "mpeg4/fap_frame.hpp"
#include "track/aam_fitter.hpp"
#include "track/tracker.hpp"

#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

namespace facedrive::track
{

struct TrackRunOptions
{
    std::filesystem::path model;                  // .aam file
    std::string input;                            // video, image, folder of images or camera:N
    std::optional<std::filesystem::path> points;  // OUT.jsonl
    std::optional<std::filesystem::path> overlay; // OUT.mp4
    std::optional<std::filesystem::path> fap;     // OUT.fap
    // Also receives the encoded FAP stream (e.g. to write it in another format) before the .fap is written.
    std::function<void(const mpeg4::FapSequence&)> fap_sequence_sink;
    std::string neutral = "auto"; // for the FAPs: "auto" (or ""), "mean" or a frame number
    bool smooth = false;          // One Euro filter on the tracked vertices
    bool irises = true; // the eye stage: irises in the points and overlay, gaze FAPs 23-26 in the .fap
    std::size_t max_frames = 0; // stop after this many frames (0: all)
    // The model's landmark refinement after each fit (landmark_refinement.hpp); an Error when the model has
    // none.
    bool refine = false;
    int refine_stages = 0; // the refinement's first N stages only (0: all)
    TrackerOptions tracker;
    AamFitterOptions fitter; // iteration caps and algorithm (--fitter)
    ProgressCallback progress;
};

struct TrackRunSummary
{
    std::size_t frames = 0;
    std::size_t tracked = 0;
    std::size_t redetected = 0;
    std::size_t lost = 0;
    std::size_t lost_episodes = 0; // runs of consecutive lost frames
    double seconds = 0;            // wall time of the whole loop (decode + fit + outputs)
    double tracker_seconds = 0;    // of which in the tracker (fitting and detection)
    double mean_iterations = 0;    // fitter iterations per frame
    // A damaged video (FrameSource::missing_frames / ended_early): the outputs cover the frames read.
    std::size_t missing_frames = 0;
    bool ended_early = false;
    std::size_t announced_frames = 0; // the container's frame count (0: unknown)
    // With --refine: frames the refinement moved (of which `refine_partial` by half or a quarter of its
    // move, the whole folding the mesh), and those where even a quarter would fold it (kept as fitted).
    std::size_t refined = 0;
    std::size_t refine_partial = 0;
    std::size_t refine_rejected = 0;

    [[nodiscard]] double frames_per_second() const { return seconds > 0 ? frames / seconds : 0; }
};

// The models a tracking run needs: the person's AAM (checked to be on Candide-3), Candide-3 itself and its
// feature point map. Throws Error naming the file when the AAM is unreadable or not a Candide-3 model.
struct TrackingModels
{
    aam::AamModel aam;
    candide::Model candide;
    candide::FdpMap fdp_map;
};
[[nodiscard]] TrackingModels load_tracking_models(const std::filesystem::path& aam_model);

// Runs the whole thing; throws Error for a bad model, input or output path, or when no output is asked for.
TrackRunSummary run_track(const TrackRunOptions& options);

} // namespace facedrive::track

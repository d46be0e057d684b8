// The live chain of `facedrive live`: every frame of a camera or video is tracked (track::Tracker driving
// the person-specific AAM), encoded into MPEG-4 FAPs (track::FapEncoder, One Euro filtered), blended on
// an animatable face model (afm::FapBlender) and rendered offscreen (render::MeshRenderer), then shown as
// one image: the frame with the tracked Candide-3 wireframe beside the animated head (the paper's Fig. 1,
// live). Tracking and animation run as a two-stage pipeline on two threads (the renderer stays on the
// calling thread, which also shows or writes the image). It lives in app because it joins track with
// afm/render, modules that do not know each other.
#pragma once

#include "core/progress.hpp"
#include "mpeg4/fap_frame.hpp"
#include "track/tracker.hpp"

#include <atomic>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace facedrive::app
{

// One frame's FAPs as the tracker encoded them (LiveOptions::on_faps).
struct LiveFapFrame
{
    const mpeg4::FapFrame& faps;
    track::FrameStatus status;
    double capture_time_ms; // when the frame came from the source, ms since the Unix epoch
    double stream_time_s;   // the frame's time in the source (container time stamp, else index / rate)
};

struct LiveOptions
{
    std::filesystem::path model;              // .aam (person-specific, Candide-3 shape)
    std::filesystem::path head;               // .afm.glb
    std::string input;                        // camera:N or a video file
    std::optional<std::filesystem::path> out; // side-by-side MP4 (atomic)
    cv::Size head_size;                       // head panel; 0 x 0: square at the input's height
    int supersample = 1;                      // renderer anti-aliasing factor
    std::size_t max_frames = 0;               // 0: until the input ends (or stop is set)
    bool neutral_first = true; // FAP neutral: the first tracked frame (else the Candide-3 mean shape)
    bool filter = true;        // One Euro filter on the FAP values
    bool pipelined = true;     // tracking on a second thread
    // Called with each composed image (e.g. cv::imshow); returning false stops the run.
    std::function<bool(const cv::Mat& image)> show;
    const std::atomic<bool>* stop = nullptr; // set from outside (e.g. SIGINT) to stop after this frame
    // Called on the tracking thread with every frame's FAPs (held while lost) right after encoding, e.g. to
    // stream them (serve::StreamServer::publish, VMC); must return quickly; its time counts as encoding.
    // Without out and show, nothing is drawn.
    std::function<void(const LiveFapFrame& frame)> on_faps;
    bool realtime = false;     // a video file is read at its frame rate, as a camera would deliver it
    ProgressCallback progress; // stage "live"
};

// Wall time summed over all frames, per part of the chain (seconds).
struct LiveStageSeconds
{
    double decode = 0;  // FrameSource::next (decode and grey conversions)
    double fit = 0;     // tracker: AAM fit, detection when needed
    double encode = 0;  // FAP encoder
    double blend = 0;   // FapBlender pose + apply
    double render = 0;  // upload, draw, read back
    double compose = 0; // wireframe overlay and the side-by-side image
    double write = 0;   // video encoder
    double show = 0;    // the show callback (window)
};

struct LiveReport
{
    std::size_t frames = 0, tracked = 0, redetected = 0, lost = 0;
    double seconds = 0;      // wall time of the frame loop (first decode to the video's rename)
    double cpu_seconds = 0;  // processor time of the process meanwhile, all threads (renderer's too)
    LiveStageSeconds stages; // summed per part (the two pipeline threads overlap)
    cv::Size image_size;     // of the composed image
    double frame_rate = 0;   // of the input (and the output video)
    std::string codec;       // output video FourCC
    std::vector<int> missing_faps;
    bool pipelined = false;
    // The input stopped delivering before it was asked to stop: a video that ended well short of its
    // announced frame count (a camera whose frames stop coming, its read failing or timing out, simply
    // ends the run). The run ends normally either way, its video holding every frame read;
    // missing_frames counts the frames a damaged video could not decode.
    bool input_ended_early = false;
    std::size_t missing_frames = 0;

    [[nodiscard]] double frames_per_second() const { return seconds > 0 ? frames / seconds : 0; }
};

// Throws Error for a bad model, head, input or output (naming it). At least one frame must be decoded.
LiveReport run_live(const LiveOptions& options);

// "camera:N" inputs.
[[nodiscard]] bool is_camera_input(const std::string& input);

} // namespace facedrive::app

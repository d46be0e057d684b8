// facedrive track: tracks a face through a video, an image, a folder of images or a camera with a
// person-specific AAM and writes what the user asks for: the per-frame points (JSONL, with both irises),
// an overlay video, an MPEG-4 FAP stream (gaze FAPs 23-26 from the irises included) and/or a Live Link
// Face CSV of ARKit weights (through interop's retargeting).
#include "app/progress_line.hpp"
#include "app/subcommand.hpp"
#include "interop/arkit_retarget.hpp"
#include "interop/stream_conversion.hpp"
#include "track/track_run.hpp"

#include <cstdio>
#include <memory>
#include <opencv2/core/utility.hpp>

namespace facedrive::app
{
namespace
{
struct TrackArgs
{
    track::TrackRunOptions run;
    std::string points, overlay, fap, arkit_csv, save_calibration, fitter = "poic";
    interop::ConversionOptions arkit{"auto", std::nullopt};
};

int run_track_command(TrackArgs& args)
{
    if (!args.overlay.empty())
    {
        args.run.overlay = args.overlay;
    }
    if (!args.points.empty())
    {
        args.run.points = args.points;
    }
    if (!args.fap.empty())
    {
        args.run.fap = args.fap;
    }
    std::unique_ptr<interop::ArkitRetarget> retarget;
    if (!args.arkit_csv.empty())
    {
        retarget = std::make_unique<interop::ArkitRetarget>(interop::ArkitRetarget::load_default());
        if (!args.save_calibration.empty())
        {
            args.arkit.save_calibration = args.save_calibration;
        }
        args.run.fap_sequence_sink = [&](const mpeg4::FapSequence& sequence)
        {
            interop::write_live_link_csv(args.arkit_csv,
                                         interop::faps_to_live_link(sequence, *retarget, args.arkit));
        };
    }
    args.run.fitter.set_algorithm(args.fitter);
    args.run.progress = stderr_progress();
    // The run keeps two cores busy itself (decoding on one thread, fitting and writing on another);
    // OpenCV's pool would only add threads that spin beside them on frames this small (perf on franck.webm:
    // kernel, TBB and sched_yield about 13% of the samples), for a little slower re-detection.
    cv::setNumThreads(1);
    const track::TrackRunSummary s = track::run_track(args.run);
    std::printf("frames %zu  tracked %zu  redetected %zu  lost %zu (%zu episodes)  %.1f frames/s  "
                "(tracker %.2f ms/frame, %.1f iterations/frame)\n",
                s.frames, s.tracked, s.redetected, s.lost, s.lost_episodes, s.frames_per_second(),
                s.frames > 0 ? 1000.0 * s.tracker_seconds / s.frames : 0.0, s.mean_iterations);
    if (args.run.refine)
    {
        std::printf(
            "refinement: %zu frames refined (%zu by half or a quarter of the move: the whole folds the "
            "mesh), %zu kept as fitted\n",
            s.refined, s.refine_partial, s.refine_rejected);
    }
    if (s.missing_frames > 0)
    {
        std::fprintf(
            stderr,
            "facedrive: warning: %s: %zu frame(s) could not be decoded (missing from the stream); the "
            "outputs skip them\n",
            args.run.input.c_str(), s.missing_frames);
    }
    if (s.ended_early)
    {
        std::fprintf(stderr,
                     "facedrive: warning: %s: the video ended after %zu of the %zu frames its container "
                     "announces (truncated or corrupt?); the outputs cover the %zu frames read\n",
                     args.run.input.c_str(), s.frames + s.missing_frames, s.announced_frames, s.frames);
    }
    return 0;
}

const Registration registration{Subcommand{
    "track",
    "Track a face with a person-specific AAM; write any of points (JSONL), overlay video, FAPs, ARKit CSV",
    [](CLI::App& app)
    {
        auto args = std::make_shared<TrackArgs>();
        auto& run = args->run;
        app.add_option("--model", run.model, "Person-specific model (.aam, from facedrive train)")
            ->required()
            ->check(CLI::ExistingFile);
        app.add_option("--input", run.input, "Video file, image, folder of images, or camera:N")->required();
        app.add_option("--points", args->points,
                       "Per-frame points, one JSON object per line (docs/track-jsonl.md)");
        app.add_option("--overlay", args->overlay,
                       "Video (.mp4, H.264) with the tracked wireframe, the irises and the status");
        app.add_option("--fap", args->fap, "MPEG-4 FAP stream (.fap) at the input frame rate");
        app.add_option("--arkit-csv", args->arkit_csv,
                       "ARKit-52 weights as a Live Link Face CSV (docs/interop.md), from the FAPs");
        app.add_option(
               "--arkit-calibration", args->arkit.calibration,
               "for --arkit-csv: 'auto' (default: the person's range over the whole take), 'none' or a "
               "calibration file")
            ->capture_default_str();
        app.add_option("--save-arkit-calibration", args->save_calibration,
                       "for --arkit-csv: write the calibration used (JSON), to reuse with live --vmc");
        app.add_option("--neutral", run.neutral,
                       "Neutral face for the FAPs: 'auto' (default: the person's relaxed face from the whole "
                       "sequence, docs/fap-encoding.md), 'mean' (the Candide-3 mean shape) or a frame number")
            ->capture_default_str();
        app.add_flag("--smooth", run.smooth, "One Euro filter on the tracked vertices (adds little lag)");
        app.add_flag("!--no-iris", run.irises,
                     "No iris tracking (no \"iris\" in the points, no pupils on the overlay, no FAPs 23-26)");
        app.add_option("--max-frames", run.max_frames, "Stop after this many frames (0: all)");
        app.add_option("--min-quality", run.tracker.min_quality,
                       "Fit quality (0..1) below which a frame is lost")
            ->check(CLI::Range(0.0, 1.0));
        app.add_option("--redetect-every", run.tracker.redetect_every,
                       "Also restart from face detection every N tracked frames (0: only when lost)");
        app.add_option("--fitter", args->fitter,
                       "AAM fitting: poic (project-out inverse compositional, fastest), sic (simultaneous, "
                       "project-out form: slower, follows appearance change) or sic-huber (robust)")
            ->capture_default_str()
            ->check(CLI::IsMember({"poic", "sic", "sic-huber"}));
        app.add_flag(
            "--refine", run.refine,
            "Move the fitted landmarks by the model's landmark refinement (trained by train --images "
            "--scheme) and the mesh with them: closer to the face (docs/landmark-accuracy.md), "
            "about 2 ms more per frame");
        app.add_option(
               "--refine-stages", run.refine_stages,
               "With --refine: run only the first N stages of the refinement (0: all; 2 of 4 cost half "
               "and keep most of the gain)")
            ->capture_default_str()
            ->check(CLI::Range(0, 64));
        return std::function<int()>([args] { return run_track_command(*args); });
    },
    400}};
} // namespace
} // namespace facedrive::app

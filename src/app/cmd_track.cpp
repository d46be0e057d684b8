// facedrive track: tracks a face through a video, an image, a folder of images or a camera with a
// person-specific AAM and writes the per-frame points (JSONL), optionally an overlay video and an MPEG-4
// FAP stream.
#include "app/progress_line.hpp"
#include "app/subcommand.hpp"
#include "track/track_run.hpp"

#include <cstdio>
#include <memory>

namespace facedrive::app
{
namespace
{
struct TrackArgs
{
    track::TrackRunOptions run;
    std::string overlay, fap, fitter = "poic";
};

int run_track_command(TrackArgs& args)
{
    if (!args.overlay.empty())
    {
        args.run.overlay = args.overlay;
    }
    if (!args.fap.empty())
    {
        args.run.fap = args.fap;
    }
    args.run.fitter.set_algorithm(args.fitter);
    args.run.progress = stderr_progress();
    const track::TrackRunSummary s = track::run_track(args.run);
    std::printf("frames %zu  tracked %zu  redetected %zu  lost %zu (%zu episodes)  %.1f frames/s  "
                "(tracker %.2f ms/frame, %.1f iterations/frame)\n",
                s.frames, s.tracked, s.redetected, s.lost, s.lost_episodes, s.frames_per_second(),
                s.frames > 0 ? 1000.0 * s.tracker_seconds / s.frames : 0.0, s.mean_iterations);
    return 0;
}

const Registration registration{Subcommand{
    "track", "Track a face with a person-specific AAM; write points (JSONL), overlay video, FAP stream",
    [](CLI::App& app)
    {
        auto args = std::make_shared<TrackArgs>();
        auto& run = args->run;
        app.add_option("--model", run.model, "Person-specific model (.aam, from facedrive train)")
            ->required()
            ->check(CLI::ExistingFile);
        app.add_option("--input", run.input, "Video file, image, folder of images, or camera:N")->required();
        app.add_option("--points", run.points,
                       "Per-frame points, one JSON object per line (docs/track-jsonl.md)")
            ->required();
        app.add_option("--overlay", args->overlay,
                       "Video (.mp4, H.264) with the tracked wireframe and status");
        app.add_option("--fap", args->fap, "MPEG-4 FAP stream (.fap) at the input frame rate");
        app.add_option("--neutral", run.neutral,
                       "Neutral face for the FAPs: 'auto' (default: the person's relaxed face from the whole "
                       "sequence, docs/fap-encoding.md), 'mean' (the Candide-3 mean shape) or a frame number")
            ->capture_default_str();
        app.add_flag("--smooth", run.smooth, "One Euro filter on the tracked vertices (adds little lag)");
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
        return std::function<int()>([args] { return run_track_command(*args); });
    },
    400}};
} // namespace
} // namespace facedrive::app

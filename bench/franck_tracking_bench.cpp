// `train --video franck.webm --auto` then `track` over the whole clip, with the training shapes corrected
// onto dlib's landmarks (the default since issue 15) and as the least-squares Candide fits left them
// (--no-correction), optionally with another fitter: frames lost, lost episodes, redetections, tracker
// time per frame, and the frame-to-frame noise of the mouth and brow FAPs (RMS of x_t - (x_t-1 + x_t+1) / 2,
// FAP units, median over the group's FAPs), so that a change to training or fitting shows what it does
// to tracking the talking face. Writes, per variant, the model, points, FAP stream, FAP plot and (with
// --overlay) the overlay video into OUT.
//   bench_franck_tracking [--out DIR] [--frames N] [--fitter poic|sic|sic-huber] [--overlay]
#include "aam/model_file.hpp"
#include "core/assets.hpp"
#include "mpeg4/fap_file.hpp"
#include "pipeline/training_pipeline.hpp"
#include "track/fap_plot.hpp"
#include "track/track_run.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

namespace
{
namespace fs = std::filesystem;
using namespace facedrive;

// Median over `faps` of each FAP's RMS deviation from the mean of its two neighbours in time.
double fap_noise(const mpeg4::FapSequence& sequence, int first, int last)
{
    std::vector<double> per_fap;
    for (int number = first; number <= last; ++number)
    {
        const mpeg4::FapId id{number};
        double sum = 0;
        int count = 0;
        for (std::size_t t = 1; t + 1 < sequence.frames.size(); ++t)
        {
            const auto& a = sequence.frames[t - 1];
            const auto& b = sequence.frames[t];
            const auto& c = sequence.frames[t + 1];
            if (a.has(id) && b.has(id) && c.has(id))
            {
                const double d = b.value(id) - 0.5 * (a.value(id) + c.value(id));
                sum += d * d;
                ++count;
            }
        }
        if (count > 0)
        {
            per_fap.push_back(std::sqrt(sum / count));
        }
    }
    if (per_fap.empty())
    {
        return 0;
    }
    std::sort(per_fap.begin(), per_fap.end());
    return per_fap[per_fap.size() / 2];
}

} // namespace

int main(int argc, char** argv)
{
    fs::path out = fs::temp_directory_path() / "facedrive_franck_tracking";
    std::size_t frames = 0;
    std::string fitter = "poic";
    bool overlay = false;
    for (int i = 1; i < argc; ++i)
    {
        if (std::strcmp(argv[i], "--out") == 0 && i + 1 < argc)
        {
            out = argv[++i];
        }
        else if (std::strcmp(argv[i], "--frames") == 0 && i + 1 < argc)
        {
            frames = static_cast<std::size_t>(std::atol(argv[++i]));
        }
        else if (std::strcmp(argv[i], "--fitter") == 0 && i + 1 < argc)
        {
            fitter = argv[++i];
        }
        else if (std::strcmp(argv[i], "--overlay") == 0)
        {
            overlay = true;
        }
        else
        {
            std::fprintf(
                stderr,
                "usage: bench_franck_tracking [--out DIR] [--frames N] [--fitter NAME] [--overlay]\n");
            return 2;
        }
    }
    fs::create_directories(out);
    const fs::path video = asset_path("video/franck.webm");
    std::printf("%-34s %7s %7s %9s %8s %10s %10s %10s\n", "variant", "frames", "lost", "episodes", "redet.",
                "ms/frame", "mouth FAP", "brow FAP");
    for (const bool correct : {false, true})
    {
        const std::string name = correct ? "corrected" : "least-squares";
        const fs::path model = out / (name + ".aam");
        if (!fs::exists(model))
        {
            pipeline::PipelineOptions options;
            options.correct_shapes = correct;
            std::fprintf(stderr, "training the %s model\n", name.c_str());
            aam::save_model(pipeline::train_from_video_auto(video, options), model);
        }
        track::TrackRunOptions run;
        run.model = model;
        run.input = video.string();
        run.points = out / (name + ".jsonl");
        run.fap = out / (name + ".fap");
        if (overlay)
        {
            run.overlay = out / (name + ".mp4");
        }
        run.max_frames = frames;
        run.fitter.set_algorithm(fitter);
        const track::TrackRunSummary s = track::run_track(run);
        const mpeg4::FapSequence faps = mpeg4::read_fap_file(*run.fap).sequence;
        track::write_fap_plot(out / (name + "_faps.png"), faps);
        // Mouth: jaw and inner lips 3-18 (less the cheek/tongue FAPs beyond), outer lips 51-60; brows 31-36.
        const double mouth = std::max(fap_noise(faps, 3, 13), fap_noise(faps, 51, 60));
        const double brow = fap_noise(faps, 31, 36);
        const std::string label = name + " (" + fitter + ")";
        std::printf("%-34s %7zu %7zu %9zu %8zu %10.3f %10.2f %10.2f\n", label.c_str(), s.frames, s.lost,
                    s.lost_episodes, s.redetected, s.frames > 0 ? 1000.0 * s.tracker_seconds / s.frames : 0.0,
                    mouth, brow);
        std::fflush(stdout);
    }
    std::printf("outputs in %s\n", out.c_str());
    return 0;
}

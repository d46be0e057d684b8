// facedrive pose-bench: tracks a rendered pose clip (pose-clip) with a person-specific AAM and scores
// every pose bin against the ground truth (docs/pose-benchmark.md).
#include "aam/model_file.hpp"
#include "app/progress_line.hpp"
#include "app/subcommand.hpp"
#include "core/atomic_output.hpp"
#include "pipeline/pose_benchmark.hpp"

#include <cstdio>
#include <memory>

namespace facedrive::app
{
namespace
{
struct PoseBenchArgs
{
    std::string clip, model, report, plot, frames;
    float constraint_3d = 0;
    pipeline::PoseBenchmarkOptions options;
};

int run_pose_bench(PoseBenchArgs& args)
{
    const aam::AamModel model = aam::load_model(args.model);
    args.options.progress = stderr_progress();
    if (args.constraint_3d > 0)
    {
        aam::Shape3dConstraintOptions c;
        c.weight = args.constraint_3d;
        args.options.fitter.constraint_3d = c;
    }
    const pipeline::PoseBenchmarkResult result = pipeline::run_pose_benchmark(args.clip, model, args.options);
    const std::string table = pipeline::pose_benchmark_table(result);
    std::printf("%s", table.c_str());
    if (!args.report.empty())
    {
        write_file_atomically(args.report, [&](std::ostream& out) { out << table; });
    }
    if (!args.frames.empty())
    {
        pipeline::write_pose_benchmark_frames(args.frames, result);
    }
    if (!args.plot.empty())
    {
        pipeline::write_pose_benchmark_plot(args.plot, result);
    }
    return 0;
}

const Registration registration{Subcommand{
    "pose-bench", "Track a rendered pose clip and score it per pose bin against the ground truth",
    [](CLI::App& app)
    {
        auto args = std::make_shared<PoseBenchArgs>();
        app.add_option("clip", args->clip, "folder written by pose-clip (sweep.mp4, truth.json)")
            ->required()
            ->check(CLI::ExistingDirectory);
        app.add_option("--model", args->model,
                       "person-specific model (.aam), e.g. trained on the clip's train.mp4")
            ->required()
            ->check(CLI::ExistingFile);
        app.add_option("--report", args->report, "write the per-bin table (Markdown) here too");
        app.add_option("--plot", args->plot, "PNG of true and tracked angles per frame");
        app.add_option("--frames", args->frames, "CSV of every frame (angles, lost, quality, error)");
        app.add_option("--constraint-3d", args->constraint_3d,
                       "2D+3D constraint weight in (0, 1] (0: the plain 2D fit)")
            ->check(CLI::Range(0.0f, 1.0f));
        app.add_option("--min-quality", args->options.tracker.min_quality, "fits below this quality are lost")
            ->capture_default_str();
        app.add_option("--bin", args->options.bin_width_deg, "bin width (degrees)")->capture_default_str();
        return std::function<int()>([args] { return run_pose_bench(*args); });
    },
    346}};
} // namespace
} // namespace facedrive::app

// facedrive pose-clip: renders a head through yaw / pitch / roll sweeps with ground truth (the pose
// benchmark's input; docs/pose-benchmark.md).
#include "app/subcommand.hpp"
#include "core/error.hpp"
#include "pipeline/pose_clip.hpp"

#include <cstdio>
#include <memory>

namespace facedrive::app
{
namespace
{
struct PoseClipArgs
{
    std::string head, out, size = "640x480", background = "plain", face_model, expression;
    pipeline::PoseClipOptions options;
};

int run_pose_clip(PoseClipArgs& args)
{
    auto& o = args.options;
    if (std::sscanf(args.size.c_str(), "%dx%d", &o.width, &o.height) != 2 || o.width < 64 || o.height < 64)
    {
        throw Error("--size: expected WIDTHxHEIGHT of at least 64x64, got '" + args.size + "'");
    }
    if (args.background != "plain" && args.background != "cluttered")
    {
        throw Error("--background: expected plain or cluttered, got '" + args.background + "'");
    }
    o.background =
        args.background == "plain" ? pipeline::ClipBackground::Plain : pipeline::ClipBackground::Cluttered;
    if (!args.face_model.empty())
    {
        o.face_model = args.face_model;
    }
    if (!args.expression.empty())
    {
        o.expression = args.expression;
    }
    const auto truth = pipeline::make_pose_clip(args.head, args.out, o);
    std::printf("wrote %s/train.mp4 (%zu frames), sweep.mp4 (%zu frames), truth.json\n", args.out.c_str(),
                truth.train.size(), truth.sweep.size());
    return 0;
}

const Registration registration{Subcommand{
    "pose-clip", "Render a head turning through known poses (train.mp4, sweep.mp4, truth.json)",
    [](CLI::App& app)
    {
        auto args = std::make_shared<PoseClipArgs>();
        auto& o = args->options;
        app.add_option("head", args->head, "head description (JSON), e.g. data/heads/leeperrysmith.head.json")
            ->required()
            ->check(CLI::ExistingFile);
        app.add_option("--out", args->out, "output folder")->required();
        app.add_option("--size", args->size, "frame size WIDTHxHEIGHT")->capture_default_str();
        app.add_option("--background", args->background, "plain or cluttered")->capture_default_str();
        app.add_option("--seed", o.seed, "seed of the training motion and the clutter")
            ->capture_default_str();
        app.add_option("--sweeps", o.sweeps, "sweeps in order: yaw pitch roll combined")
            ->capture_default_str();
        app.add_option("--yaw-max", o.yaw_max_deg, "yaw range +- degrees")->capture_default_str();
        app.add_option("--pitch-max", o.pitch_max_deg, "pitch range +- degrees")->capture_default_str();
        app.add_option("--roll-max", o.roll_max_deg, "roll range +- degrees")->capture_default_str();
        app.add_option("--step", o.step_deg, "largest angle change per frame (degrees)")
            ->capture_default_str();
        app.add_option("--training-frames", o.training_frames, "frames of the frontal-ish training part")
            ->capture_default_str();
        app.add_option("--face-model", args->face_model, "the head's .afm.glb (build-head): for --expression")
            ->check(CLI::ExistingFile);
        app.add_option("--expression", args->expression,
                       "FAP stream played (looped) on the face, e.g. joy.fap")
            ->check(CLI::ExistingFile);
        return std::function<int()>([args] { return run_pose_clip(*args); });
    },
    345}};
} // namespace
} // namespace facedrive::app

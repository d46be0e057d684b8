// facedrive train: trains a person-specific AAM (issue 4) from annotated images or automatically from a
// video or an image directory, and writes the .aam model.
#include "aam/model_file.hpp"
#include "app/progress_line.hpp"
#include "app/subcommand.hpp"
#include "core/error.hpp"
#include "pipeline/training_pipeline.hpp"

#include <chrono>
#include <cstdio>
#include <memory>

namespace facedrive::app
{
namespace
{
struct TrainArgs
{
    std::string images, video, scheme, out;
    bool automatic = false, no_pose_augmentation = false, no_unit_augmentation = false;
    pipeline::PipelineOptions options;
};

void print_summary(const aam::AamModel& model)
{
    std::printf("trained from %d samples (%s, %s); box-to-shape from %d detections\n",
                model.settings.sample_count, model.settings.source.c_str(), model.settings.scheme.c_str(),
                model.box_to_shape.samples);
    for (std::size_t l = 0; l < model.levels.size(); ++l)
    {
        const auto& level = model.levels[l];
        std::printf(
            "  level %zu: frame %dx%d, %d pixels, %d shape modes (%.1f%% variance), %d appearance modes "
            "(%.1f%%)\n",
            l, level.warp.width, level.warp.height, level.warp.pixel_count(), level.shape.mode_count(),
            100.0 * level.shape.retained_variance, level.appearance.mode_count(),
            100.0 * level.appearance.retained_variance);
    }
}

int train(TrainArgs& args)
{
    if (args.images.empty() == args.video.empty())
    {
        throw Error("train: give exactly one of --images DIR or --video FILE");
    }
    if (!args.video.empty() && !args.automatic)
    {
        throw Error("train: --video needs --auto (videos carry no landmark files)");
    }
    if (!args.images.empty() && args.automatic == !args.scheme.empty())
    {
        throw Error("train: with --images give either --scheme cootes58|ibug68 or --auto");
    }
    args.options.training.progress = stderr_progress();
    if (args.no_pose_augmentation)
    {
        args.options.pose_augmentation.reset();
    }
    if (args.no_unit_augmentation)
    {
        args.options.unit_augmentation.reset();
    }
    const auto start = std::chrono::steady_clock::now();
    const aam::AamModel model =
        !args.video.empty() ? pipeline::train_from_video_auto(args.video, args.options)
        : args.automatic    ? pipeline::train_from_images_auto(args.images, args.options)
                            : pipeline::train_from_annotated_images(args.images, args.scheme, args.options);
    aam::save_model(model, args.out);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    print_summary(model);
    std::printf("wrote %s in %.1f s\n", args.out.c_str(), seconds);
    return 0;
}

const Registration registration{Subcommand{
    "train", "Train a person-specific AAM from annotated images, or automatically from a video or images",
    [](CLI::App& app)
    {
        auto args = std::make_shared<TrainArgs>();
        auto& o = args->options;
        app.add_option("--images", args->images, "Directory of training images")
            ->check(CLI::ExistingDirectory);
        app.add_option("--video", args->video, "Training video (with --auto)")->check(CLI::ExistingFile);
        app.add_option("--scheme", args->scheme, "Landmark files beside the images: NAME.58.pts or NAME.pts")
            ->check(CLI::IsMember({"cootes58", "ibug68"}));
        app.add_flag("--auto", args->automatic, "Annotate automatically (Viola-Jones + dlib 68 landmarks)");
        app.add_option("--frames", o.frames, "Automatic: images/frames chosen for training")
            ->capture_default_str()
            ->check(CLI::Range(2, 10000));
        app.add_option("--candidates", o.candidates, "Automatic video: frames examined (evenly spaced)")
            ->capture_default_str()
            ->check(CLI::Range(2, 100000));
        app.add_flag(
            "--no-correction{false}", o.correct_shapes,
            "Train on the least-squares Candide fits as they are (default: each fit corrected to pass "
            "through its landmarks)");
        app.add_option("--out", args->out, "Model file to write (.aam)")->required();
        app.add_flag(
            "--no-pose-augmentation", args->no_pose_augmentation,
            "Automatic: shape modes from the frames' own poses only (no turned copies of their 3D fits)");
        app.add_flag("--no-unit-augmentation", args->no_unit_augmentation,
                     "--images --scheme: shape modes from the training shapes only (no copies moved along "
                     "Candide-3's action units, data/pipeline/unit_augmentation.json)");
        app.add_option("--levels", o.training.levels, "Pyramid levels")
            ->capture_default_str()
            ->check(CLI::Range(1, 4));
        app.add_option("--width", o.training.shape.mean_width_px,
                       "Width of the mean shape at level 0 (pixels)")
            ->capture_default_str()
            ->check(CLI::Range(24.0f, 400.0f));
        app.add_option("--shape-variance", o.training.shape.retained_variance, "Retained shape variance")
            ->capture_default_str()
            ->check(CLI::Range(0.5, 1.0));
        app.add_option("--appearance-variance", o.training.appearance.retained_variance,
                       "Retained appearance variance")
            ->capture_default_str()
            ->check(CLI::Range(0.5, 1.0));
        app.add_option("--max-shape-modes", o.training.shape.max_modes)
            ->capture_default_str()
            ->check(CLI::Range(0, 60));
        app.add_option("--max-appearance-modes", o.training.appearance.max_modes)
            ->capture_default_str()
            ->check(CLI::Range(0, 200));
        return std::function<int()>([args] { return train(*args); });
    },
    300}};
} // namespace
} // namespace facedrive::app

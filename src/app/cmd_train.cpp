// facedrive train: trains a person-specific AAM (issue 4) from annotated images or automatically from a
// video or an image directory, and writes the .aam model.
#include "aam/model_file.hpp"
#include "app/contact_sheet.hpp"
#include "app/progress_line.hpp"
#include "app/subcommand.hpp"
#include "core/atomic_output.hpp"
#include "core/error.hpp"
#include "pipeline/training_pipeline.hpp"

#include <chrono>
#include <cstdio>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>

namespace facedrive::app
{
namespace
{
struct TrainArgs
{
    std::string images, video, scheme, out, views_sheet;
    bool automatic = false, no_pose_augmentation = false, no_unit_augmentation = false, no_refinement = false;
    std::optional<double> shape_variance; // --shape-variance; unset: the defaults below
    pipeline::PipelineOptions options;
};

std::string number_text(double value)
{
    char text[32];
    std::snprintf(text, sizeof text, "%g", value);
    return text;
}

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

// The first chosen frame's synthesised turned views, each cropped around its shape with the shape's
// vertices drawn and its (pitch, yaw) offset written on it.
class ViewsSheet
{
public:
    void add(std::size_t frame, const Eigen::Vector2d& pitch_yaw_deg, const cv::Mat& view,
             const Eigen::Matrix2Xf& shape)
    {
        if (frame != 0)
        {
            return;
        }
        const Eigen::Vector2f lo = shape.rowwise().minCoeff();
        const Eigen::Vector2f hi = shape.rowwise().maxCoeff();
        const float margin = 0.15f * (hi - lo).maxCoeff();
        const cv::Rect box = cv::Rect(cv::Point(cvFloor(lo.x() - margin), cvFloor(lo.y() - margin)),
                                      cv::Point(cvCeil(hi.x() + margin), cvCeil(hi.y() + margin))) &
                             cv::Rect(0, 0, view.cols, view.rows);
        cv::Mat cell;
        cv::cvtColor(view(box), cell, cv::COLOR_GRAY2BGR);
        const double zoom = cell_height_px / static_cast<double>(box.height);
        cv::resize(cell, cell, cv::Size(cvRound(box.width * zoom), cell_height_px));
        for (Eigen::Index i = 0; i < shape.cols(); ++i)
        {
            const cv::Point p(cvRound((shape(0, i) - static_cast<float>(box.x)) * zoom),
                              cvRound((shape(1, i) - static_cast<float>(box.y)) * zoom));
            cv::circle(cell, p, 2, cv::Scalar(0, 220, 255), cv::FILLED, cv::LINE_AA);
        }
        cv::Mat fixed(cell_height_px, cell_width_px, CV_8UC3, cv::Scalar(30, 30, 30));
        const int w = std::min(cell.cols, cell_width_px);
        cell(cv::Rect((cell.cols - w) / 2, 0, w, cell_height_px))
            .copyTo(fixed(cv::Rect((cell_width_px - w) / 2, 0, w, cell_height_px)));
        label(fixed,
              "pitch " + std::to_string(cvRound(pitch_yaw_deg.x())) + " yaw " +
                  std::to_string(cvRound(pitch_yaw_deg.y())),
              0);
        cells_.push_back(fixed);
    }

    void write(const std::filesystem::path& file) const
    {
        if (cells_.empty())
        {
            throw Error(file.string() +
                        ": no turned views were made (they need --auto with pose augmentation)");
        }
        AtomicOutput output(file);
        if (!cv::imwrite(output.temp_path().string(), tile(cells_, 4)))
        {
            throw Error(file.string() + ": cannot write the turned-views picture");
        }
        output.commit();
    }

private:
    static constexpr int cell_height_px = 300;
    static constexpr int cell_width_px = 240;
    std::vector<cv::Mat> cells_;
};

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
    if (args.no_refinement)
    {
        args.options.refinement.reset();
    }
    if (args.shape_variance)
    {
        args.options.training.shape.retained_variance = *args.shape_variance;
        if (args.options.pose_augmentation)
        {
            args.options.pose_augmentation->shape_variance = *args.shape_variance;
        }
    }
    if (args.no_unit_augmentation)
    {
        args.options.unit_augmentation.reset();
    }
    ViewsSheet sheet;
    if (!args.views_sheet.empty())
    {
        args.options.on_turned_view = [&sheet](std::size_t frame, const Eigen::Vector2d& offset,
                                               const cv::Mat& view, const Eigen::Matrix2Xf& shape)
        { sheet.add(frame, offset, view, shape); };
    }
    const auto start = std::chrono::steady_clock::now();
    const aam::AamModel model =
        !args.video.empty() ? pipeline::train_from_video_auto(args.video, args.options)
        : args.automatic    ? pipeline::train_from_images_auto(args.images, args.options)
                            : pipeline::train_from_annotated_images(args.images, args.scheme, args.options);
    aam::save_model(model, args.out);
    if (!args.views_sheet.empty())
    {
        sheet.write(args.views_sheet);
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    print_summary(model);
    if (model.refinement)
    {
        std::printf("  landmark refinement: %zu landmarks, %zu stages (track --refine)\n",
                    model.refinement->points.size(), model.refinement->regressor.stages().size());
    }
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
        app.add_flag("--no-turned-views{false}", o.turned_views,
                     "Automatic: the turned copies join the shape model only (default: each chosen frame is "
                     "also rendered at those poses and the views train the appearance too)");
        app.add_option("--views-sheet", args->views_sheet,
                       "Automatic: PNG of the first chosen frame's synthesised turned views");
        app.add_flag("--no-unit-augmentation", args->no_unit_augmentation,
                     "--images --scheme: shape modes from the training shapes only (no copies moved along "
                     "Candide-3's action units, data/pipeline/unit_augmentation.json)");
        app.add_flag("--no-refinement", args->no_refinement,
                     "--images --scheme: no landmark refinement in the model (default: trained on the same "
                     "images, for track --refine)");
        app.add_option("--levels", o.training.levels, "Pyramid levels")
            ->capture_default_str()
            ->check(CLI::Range(1, 4));
        app.add_option("--width", o.training.shape.mean_width_px,
                       "Width of the mean shape at level 0 (pixels)")
            ->capture_default_str()
            ->check(CLI::Range(24.0f, 400.0f));
        const double augmented_variance = o.pose_augmentation && o.pose_augmentation->shape_variance
                                              ? *o.pose_augmentation->shape_variance
                                              : o.training.shape.retained_variance;
        app.add_option("--shape-variance", args->shape_variance,
                       "Retained shape variance (default " + number_text(o.training.shape.retained_variance) +
                           "; --auto, whose turned poses add pose variance that would crowd out expression "
                           "modes: " +
                           number_text(augmented_variance) + ", data/pipeline/pose_augmentation.json)")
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

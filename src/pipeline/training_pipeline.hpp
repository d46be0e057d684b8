// The `facedrive train` pipeline: from a directory of annotated images (landmark scheme cootes58 or
// ibug68) or automatically from a video / image directory (Viola-Jones + dlib 68 landmarks + frame
// selection covering the shape variety), fit Candide-3 to every chosen image's landmarks, correct the fit
// so it passes through them, keep the triangles that face the camera, and train the AAM (aam/train.hpp). It
// opens files and runs detectors, so it lives in the pipeline layer above the model modules; images are
// recognised by the frame source's one list of image types (track::is_image_file).
#pragma once

#include "aam/model.hpp"
#include "aam/train.hpp"
#include "pipeline/pose_augmentation.hpp"
#include "pipeline/unit_augmentation.hpp"

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace facedrive::pipeline
{

struct PipelineOptions
{
    aam::TrainingOptions training;
    int frames = 40;      // automatic annotation: images / frames kept for training
    int candidates = 400; // automatic annotation of a video: frames examined, evenly spaced over the clip
    // A candidate whose Candide fit residual exceeds this many times the median is a landmark failure.
    float fit_outlier_factor = 3.0f;
    // Correct each fitted Candide shape so it passes through its landmarks (candide/landmark_correction.hpp);
    // false trains on the least-squares fits as they are.
    bool correct_shapes = true;
    // Automatic annotation: the chosen frames' Candide-3 fits turned through these poses join the shape
    // model (pose_augmentation.hpp, data/pipeline/pose_augmentation.json); nullopt: the shape model learns
    // only the poses seen. Its shape_variance, when set, replaces training.shape.retained_variance for
    // automatic training.
    std::optional<PoseAugmentationOptions> pose_augmentation = load_pose_augmentation_options();
    // With pose augmentation: each chosen frame is also rendered at those poses (turned_views.hpp) and
    // the views train shape AND appearance; false: the turned shapes join the shape model only.
    bool turned_views = true;
    // Called with every synthesised view (chosen frame index, (pitch, yaw) offset in degrees, the view and
    // its shape on the AAM mesh), e.g. to draw them; empty: not called.
    std::function<void(std::size_t, const Eigen::Vector2d&, const cv::Mat&, const Eigen::Matrix2Xf&)>
        on_turned_view;
    // Annotated images: every training shape moved along Candide-3's action (and shape) units joins the
    // shape model (unit_augmentation.hpp, data/pipeline/unit_augmentation.json); nullopt: only the shapes
    // seen. Automatic annotation does not use it.
    std::optional<UnitAugmentationOptions> unit_augmentation = load_unit_augmentation_options();
    // Annotated images: the landmark refinement (aam/landmark_regressor.hpp) trained on the same stills and
    // stored in the model for `track --refine`; nullopt: none. Automatic annotation does not train it.
    std::optional<aam::LandmarkRegressorOptions> refinement = aam::LandmarkRegressorOptions{};
    std::filesystem::path cascade;   // empty: detect::default_cascade_path()
    std::filesystem::path predictor; // empty: detect::default_predictor_path()
};

// Images in `dir` (track::is_image_file), sorted by name. Throws Error if there are none.
[[nodiscard]] std::vector<std::filesystem::path> list_images(const std::filesystem::path& dir);

// The landmark file of an image for a scheme: NAME.58.pts (cootes58), NAME.pts (ibug68).
[[nodiscard]] std::filesystem::path landmark_file_for(const std::filesystem::path& image,
                                                      const std::string& scheme);

// --images DIR --scheme cootes58|ibug68: the images that have the scheme's landmark file (at least 2).
[[nodiscard]] aam::AamModel train_from_annotated_images(const std::filesystem::path& dir,
                                                        const std::string& scheme,
                                                        const PipelineOptions& options);

// --images DIR --auto: detection + dlib landmarks per image, images without a face skipped.
[[nodiscard]] aam::AamModel train_from_images_auto(const std::filesystem::path& dir,
                                                   const PipelineOptions& options);

// --video FILE --auto [--frames N].
[[nodiscard]] aam::AamModel train_from_video_auto(const std::filesystem::path& video,
                                                  const PipelineOptions& options);

} // namespace facedrive::pipeline

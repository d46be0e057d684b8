// The `facedrive train` pipeline: from a directory of annotated images (landmark scheme cootes58 or
// ibug68) or automatically from a video / image directory (Viola-Jones + dlib 68 landmarks + frame
// selection covering the shape variety), fit Candide-3 to every chosen image's landmarks, correct the fit
// so it passes through them, keep the triangles that face the camera, and train the AAM (train.hpp).
#pragma once

#include "aam/train.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace facedrive::aam
{

struct PipelineOptions
{
    TrainingOptions training;
    int frames = 40;      // automatic annotation: images / frames kept for training
    int candidates = 400; // automatic annotation of a video: frames examined, evenly spaced over the clip
    // A candidate whose Candide fit residual exceeds this many times the median is a landmark failure.
    float fit_outlier_factor = 3.0f;
    // Correct each fitted Candide shape so it passes through its landmarks (candide/landmark_correction.hpp);
    // false trains on the least-squares fits as they are.
    bool correct_shapes = true;
    std::filesystem::path cascade;   // empty: detect::default_cascade_path()
    std::filesystem::path predictor; // empty: detect::default_predictor_path()
};

// Images in `dir` (png, jpg, jpeg, bmp, ppm, pgm), sorted by name. Throws Error if there are none.
[[nodiscard]] std::vector<std::filesystem::path> list_images(const std::filesystem::path& dir);

// The landmark file of an image for a scheme: NAME.58.pts (cootes58), NAME.pts (ibug68).
[[nodiscard]] std::filesystem::path landmark_file_for(const std::filesystem::path& image,
                                                      const std::string& scheme);

// --images DIR --scheme cootes58|ibug68: the images that have the scheme's landmark file (at least 2).
[[nodiscard]] AamModel train_from_annotated_images(const std::filesystem::path& dir,
                                                   const std::string& scheme, const PipelineOptions& options);

// --images DIR --auto: detection + dlib landmarks per image, images without a face skipped.
[[nodiscard]] AamModel train_from_images_auto(const std::filesystem::path& dir,
                                              const PipelineOptions& options);

// --video FILE --auto [--frames N].
[[nodiscard]] AamModel train_from_video_auto(const std::filesystem::path& video,
                                             const PipelineOptions& options);

} // namespace facedrive::aam

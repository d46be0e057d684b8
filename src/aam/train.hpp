// Training a person-specific AAM from images with known 2D shapes (Matthews & Baker 2004, section 2):
// Procrustes + shape PCA (shape_model.hpp), one level per pyramid step with its own warp tables and
// appearance PCA, the POIC precomputation per level, and the box-to-shape relation for initialisation.
// Generic over the mesh: a shape is any 2 x N point set with a triangle list.
#pragma once

#include "aam/image_pyramid.hpp"
#include "aam/model.hpp"
#include "core/progress.hpp"

#include <opencv2/core.hpp>
#include <optional>
#include <vector>

namespace facedrive::aam
{

struct TrainingSample
{
    cv::Mat image;                    // grey, CV_8UC1 or CV_32FC1 (0..255)
    Eigen::Matrix2Xf shape;           // 2 x N image points (pixel centres at integers)
    std::optional<cv::Rect> face_box; // Viola-Jones box of this face, when one was found
};

struct TrainingOptions
{
    ShapeModelOptions shape;
    AppearanceModelOptions appearance;
    int levels = 2; // pyramid levels (each half the frame size of the previous)
    int frame_margin_px = 2;
    // Shapes that join the shape model only (no image, no texture): e.g. the training fits' 3D shapes
    // turned through the pose range, so the shape modes carry head rotation (pipeline/pose_augmentation).
    std::vector<Eigen::Matrix2Xf> shape_only_samples;
    ProgressCallback progress;
};

// Throws Error for fewer than 2 samples, inconsistent shapes, or a degenerate model.
[[nodiscard]] AamModel train_model(const std::vector<TrainingSample>& samples,
                                   const std::vector<Triangle>& triangles, const TrainingOptions& options);

// The box-to-shape relation of `mean` (level 0 s0) over shapes with boxes (others ignored); guessed from
// the shapes' extent when none has a box.
[[nodiscard]] BoxToShape learn_box_to_shape(const Eigen::Matrix2Xf& mean,
                                            const std::vector<TrainingSample>& samples);

// The texture of sample `shape` in `image` on a level (normalised, as the appearance model sees it).
[[nodiscard]] Eigen::VectorXf level_texture(const AamLevel& level, const ImagePyramid& pyramid,
                                            const Eigen::Matrix2Xf& shape);

} // namespace facedrive::aam

// Shape modes that carry head rotation: a person-specific AAM trained on a short, roughly frontal stretch
// has 2D shape modes that cannot express a turned head (a turn is not a face deformation), so the fit
// leaves the face at 25-30 degrees. Each training frame's Candide-3 fit (pose, shape and animation units:
// a 3D face) is turned through a grid of out-of-plane rotations and projected with its own scale and
// position; those 2D shapes join the shape model (aam::TrainingOptions::shape_only_samples), never the
// appearance model. The modes then span the projections of the person's 3D face over the pose range, as
// Xiao et al. (CVPR 2004) show a 2D model must to represent the 3D model's instances.
#pragma once

#include "candide/fit.hpp"

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <vector>

namespace facedrive::pipeline
{

struct PoseAugmentationOptions
{
    // Out-of-plane offsets (pitch, yaw) in degrees (MPEG-4 signs, docs/head-pose.md) applied to every
    // training fit; roll is in the image plane, which the shape model's similarity already covers.
    std::vector<Eigen::Vector2d> pitch_yaw_deg;
    // The face's depth against Candide-3's (data/candide/face_depth.json): a fit is deepened by it before it
    // is turned, so a view labelled with an angle shows what a real head shows at that angle.
    double depth_scale = 1.0;
    // The share of the training shapes' variance the shape modes keep when these turns join them (the
    // file's "shape_variance"; absent: aam::ShapeModelOptions' own). The turns add pose variance, so at the
    // annotated-image threshold (0.95) fewer expression modes pass the cut (docs/pose-benchmark.md).
    std::optional<double> shape_variance;
};

// Reads the offsets from data/pipeline/pose_augmentation.json (or `path`) and the depth from
// data/candide/face_depth.json; throws Error naming the file for a bad entry (a shape_variance outside
// [0.5, 1] included).
[[nodiscard]] PoseAugmentationOptions load_pose_augmentation_options(const std::filesystem::path& path = {});

// One 2D shape (2 x vertices, image pixels) per fit and offset, fits in order.
[[nodiscard]] std::vector<Eigen::Matrix2Xf> turned_shapes(const std::vector<candide::FitResult>& fits,
                                                          const PoseAugmentationOptions& options);

} // namespace facedrive::pipeline

// Module pipeline: work that combines the model modules and opens files or runs detectors, above them:
// automatic and annotated AAM training from videos and image folders (training_pipeline.hpp, images
// recognised by track::is_image_file), shape modes that carry head rotation (pose_augmentation.hpp),
// rendered head-pose clips with ground truth (pose_clip.hpp) and the pose benchmark that tracks and
// scores them (pose_benchmark.hpp). Depends on aam, track, detect and render.
#pragma once

#include "pipeline/pose_augmentation.hpp"
#include "pipeline/pose_benchmark.hpp"
#include "pipeline/pose_clip.hpp"
#include "pipeline/training_pipeline.hpp"

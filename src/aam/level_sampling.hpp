// Sampling an image onto a pyramid level's reference frame: pick the image octave whose pixel density
// matches the level's frame (so a large face is not sampled with aliasing), map the shape into that
// octave and gather-warp. Training and fitting use the same rule.
#pragma once

#include "aam/image_pyramid.hpp"
#include "aam/shape_model.hpp"
#include "aam/warp_table.hpp"

#include <Eigen/Core>
#include <cmath>

namespace facedrive::aam
{

// The octave for sampling a face of image shape `shape` (octave-0 pixels) onto a frame whose mean shape
// is `frame_mean`.
[[nodiscard]] int octave_for_shape(const Eigen::Matrix2Xf& frame_mean, const Eigen::Matrix2Xf& shape,
                                   int octave_count);

// Warps pyramid octave `octave` by `shape` (octave-0 pixels) onto the frame; out has table.pixel_count()
// floats. `scratch` (2 x N) receives the shape in octave coordinates (no allocation once sized).
WarpSums sample_level(const ImagePyramid& pyramid, int octave, const Eigen::Matrix2Xf& shape,
                      const WarpTable& table, Eigen::Matrix2Xf& scratch, float* out);

} // namespace facedrive::aam

// Piecewise-affine warp onto the mean shape through precomputed per-pixel tables (Matthews & Baker 2004,
// section 4.1.1; the triangle-id / barycentric design OpenFace's PAW also uses): every pixel of the
// reference frame inside the base mesh s0 is listed once (mask-compacted, row-major order) with its
// triangle and barycentric weights, so warping an image by any shape is, per pixel, x = sum_k w_k v_k
// followed by one bilinear read.
#pragma once

#include "aam/shape_model.hpp"

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace facedrive::aam
{

struct WarpTable
{
    int width = 0; // reference frame, pixels
    int height = 0;
    Eigen::Vector2f origin{0, 0};        // frame pixel of the shape origin: frame = shape point + origin
    std::vector<std::int32_t> pixel;     // frame index y * width + x of each masked pixel
    std::vector<std::uint16_t> triangle; // triangle of each masked pixel
    std::vector<std::array<float, 3>> weights; // barycentric weights for the triangle's 3 vertices
    std::vector<Triangle> triangles;

    [[nodiscard]] int pixel_count() const { return static_cast<int>(pixel.size()); }
};

// Tables for the mesh (base shape, centred on the origin) with `margin_px` free pixels around it.
// Pixel centres are at integer coordinates. Throws Error for degenerate input (no pixels inside).
[[nodiscard]] WarpTable build_warp_table(const Eigen::Matrix2Xf& base_shape,
                                         const std::vector<Triangle>& triangles, int margin_px = 2);

// Samples `image` (CV_32FC1) at W(x) for every masked pixel x, the warp taking the base mesh onto `shape`
// (2 x N image points, pixel centres at integers), bilinear with border clamping. `out` must hold
// pixel_count() floats. Returns the sum and sum of squares of the samples (for photometric normalisation).
struct WarpSums
{
    double sum = 0;
    double sum_squares = 0;
};
WarpSums warp_image(const cv::Mat& image, const Eigen::Matrix2Xf& shape, const WarpTable& table, float* out);

// How much of each triangle faces the camera under the warp onto `shape`: its signed area in `shape`
// against its area in `base_shape`, divided by the same ratio for the whole mesh (so scale does not
// count), clipped to [0, 1]; 0 for a triangle folded over. A head turn foreshortens and folds the far
// cheek and the side of the nose. `weights` is resized to one value per triangle (no allocation once
// sized).
void triangle_visibility(const Eigen::Matrix2Xf& base_shape, const Eigen::Matrix2Xf& shape,
                         const WarpTable& table, std::vector<float>& weights);

// sqrt(sum w_t(x) v(x)^2 / sum w_t(x)) over the masked pixels, w_t(x) the weight of the pixel's
// triangle; infinity when every weight is 0.
[[nodiscard]] float triangle_weighted_rms(const WarpTable& table, const float* values,
                                          const std::vector<float>& weights);

// The image positions W(x) of all masked pixels (2 x pixel_count()), for tests and drawing.
[[nodiscard]] Eigen::Matrix2Xf warp_positions(const Eigen::Matrix2Xf& shape, const WarpTable& table);

// A masked-pixel vector as a frame-sized CV_32FC1 image (`background` outside the mask).
[[nodiscard]] cv::Mat to_frame_image(const WarpTable& table, const float* values, float background = 0);

} // namespace facedrive::aam

// Anti-aliasing after the fact: the staircase edges of an image rendered with one sample per pixel are
// smoothed along their direction (the fast approximate method of Lottes, "FXAA", NVIDIA 2009: where the
// local luma contrast is high, the edge direction is estimated from the four diagonal neighbours and the
// image is resampled along it; a sample that overshoots the neighbourhood's luma falls back to the
// narrower blend). Flat and gently shaded regions (most of a head) are copied unchanged. On the CPU, as
// llvmpipe's texture sampling makes a full-screen pass cost more than the supersampling it replaces.
#pragma once

#include <opencv2/core.hpp>

namespace facedrive::render
{

struct EdgeSmoothingOptions
{
    // A pixel is smoothed where max - min luma of it and its 4 neighbours exceeds this fraction of the
    // maximum, and at least `min_contrast` (luma 0..1).
    float relative_contrast = 0.125f;
    float min_contrast = 1.0f / 24.0f;
    float max_span = 8.0f; // the farthest a sample is taken along the edge, in pixels
};

// Reusable buffers: the first call sizes them, later calls of the same size allocate nothing.
class EdgeSmoother
{
public:
    explicit EdgeSmoother(const EdgeSmoothingOptions& options = {}) : options_(options) {}
    // `out` (CV_8UC3, resized if needed) is `bgr` (CV_8UC3) with its edges smoothed; `out` must not be
    // `bgr`.
    void apply(const cv::Mat& bgr, cv::Mat& out);

private:
    EdgeSmoothingOptions options_;
    cv::Mat luma_; // CV_32FC1, 0..1
};

} // namespace facedrive::render

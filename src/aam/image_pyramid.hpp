// Gaussian image pyramid (float grey) and the coordinate change between its octaves, shared by training
// and fitting so both sample the face at the density closest to the reference frame's.
#pragma once

#include "aam/similarity.hpp"

#include <opencv2/core.hpp>
#include <vector>

namespace facedrive::aam
{

class ImagePyramid
{
public:
    // Octave 0 = `gray` converted to CV_32FC1 (values as given, e.g. 0..255); octave o+1 = pyrDown(o).
    // Reuses its buffers when the size does not change (no allocation per frame).
    void build(const cv::Mat& gray, int octaves);
    [[nodiscard]] int octave_count() const { return count_; }
    [[nodiscard]] const cv::Mat& octave(int o) const { return octaves_[static_cast<std::size_t>(o)]; }

private:
    std::vector<cv::Mat> octaves_;
    int count_ = 0;
};

// Maps octave-0 pixel coordinates (pixel centres at integers) into octave o's: x_o = (x + 0.5) / 2^o - 0.5.
[[nodiscard]] Similarity octave_transform(int octave);

// The octave whose sampling density best matches a warp that has `image_px_per_frame_px` octave-0 image
// pixels per reference-frame pixel (round(log2)), clamped to [0, octave_count - 1].
[[nodiscard]] int choose_octave(float image_px_per_frame_px, int octave_count);

// Octaves to build for images of this size (down to a shorter side of about 32 px, at most 6).
[[nodiscard]] int octaves_for_size(const cv::Size& size);

} // namespace facedrive::aam

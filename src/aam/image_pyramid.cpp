#include "aam/image_pyramid.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace facedrive::aam
{

void ImagePyramid::build(const cv::Mat& gray, int octaves)
{
    if (gray.empty() || gray.channels() != 1)
    {
        throw Error("ImagePyramid::build needs a non-empty single-channel image");
    }
    octaves = std::max(1, octaves);
    if (static_cast<int>(octaves_.size()) < octaves)
    {
        octaves_.resize(static_cast<std::size_t>(octaves));
    }
    if (gray.type() == CV_32FC1)
    {
        gray.copyTo(octaves_[0]);
    }
    else
    {
        gray.convertTo(octaves_[0], CV_32F);
    }
    count_ = 1;
    for (int o = 1; o < octaves; ++o)
    {
        const cv::Mat& previous = octaves_[static_cast<std::size_t>(o - 1)];
        if (previous.cols < 8 || previous.rows < 8)
        {
            break;
        }
        cv::pyrDown(previous, octaves_[static_cast<std::size_t>(o)]);
        ++count_;
    }
}

Similarity octave_transform(int octave)
{
    const float f = std::ldexp(1.0f, -octave);
    return Similarity{f - 1, 0, 0.5f * f - 0.5f, 0.5f * f - 0.5f};
}

int choose_octave(float image_px_per_frame_px, int octave_count)
{
    const int o =
        image_px_per_frame_px > 0 ? static_cast<int>(std::lround(std::log2(image_px_per_frame_px))) : 0;
    return std::clamp(o, 0, std::max(0, octave_count - 1));
}

int octaves_for_size(const cv::Size& size)
{
    int octaves = 1;
    int side = std::min(size.width, size.height);
    while (side >= 64 && octaves < 6)
    {
        side /= 2;
        ++octaves;
    }
    return octaves;
}

} // namespace facedrive::aam

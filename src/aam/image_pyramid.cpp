#include "aam/image_pyramid.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace facedrive::aam
{
namespace
{

// Octave sizes follow pyrDown's: each side halved, rounded up (so side_o = ceil(side_0 / 2^o)).
int side_at(int side, int octave)
{
    return (side + (1 << octave) - 1) >> octave;
}

} // namespace

void ImagePyramid::build(const cv::Mat& gray, int octaves)
{
    build_region(gray, octaves, cv::Rect(0, 0, gray.cols, gray.rows));
    compute_up_to(count_ - 1);
}

void ImagePyramid::build_region(const cv::Mat& gray, int octaves, const cv::Rect& region)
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
    source_ = gray;
    count_ = 1;
    while (count_ < octaves && side_at(gray.cols, count_ - 1) >= 8 && side_at(gray.rows, count_ - 1) >= 8)
    {
        ++count_;
    }
    built_ = 0;
    set_region(region);
    // Every buffer at its largest now, so a region that moves or grows later allocates nothing.
    for (int o = 1; o < count_; ++o)
    {
        octaves_[static_cast<std::size_t>(o)].create(side_at(gray.rows, o), side_at(gray.cols, o), CV_32FC1);
    }
    const auto largest_rows =
        static_cast<std::size_t>(gray.rows) * static_cast<std::size_t>(side_at(gray.cols, 1));
    if (rows_.size() < largest_rows)
    {
        rows_.resize(largest_rows);
    }
    if (gray.type() != CV_32FC1)
    {
        converted_.create(gray.size(), CV_32FC1);
    }
}

void ImagePyramid::set_region(const cv::Rect& region)
{
    // Aligned to whole pixels of the coarsest octave, so every pyrDown starts on an even pixel and the
    // octave-o region is exactly the pyrDown of the octave-(o - 1) one.
    const int step = 1 << (count_ - 1);
    const int x0 = std::clamp(region.x, 0, source_.cols) / step * step;
    const int y0 = std::clamp(region.y, 0, source_.rows) / step * step;
    const int x1 = std::min(source_.cols,
                            (std::clamp(region.x + region.width, 0, source_.cols) + step - 1) / step * step);
    const int y1 = std::min(source_.rows,
                            (std::clamp(region.y + region.height, 0, source_.rows) + step - 1) / step * step);
    region_ = cv::Rect(x0, y0, std::max(0, x1 - x0), std::max(0, y1 - y0));
    if (region_.empty())
    {
        region_ = cv::Rect(0, 0, source_.cols, source_.rows);
    }
}

cv::Rect ImagePyramid::region_at(int o) const
{
    const int x0 = region_.x >> o;
    const int y0 = region_.y >> o;
    return {x0, y0, side_at(region_.x + region_.width, o) - x0, side_at(region_.y + region_.height, o) - y0};
}

void ImagePyramid::compute_up_to(int o)
{
    for (; built_ <= o; ++built_)
    {
        const auto k = static_cast<std::size_t>(built_);
        if (built_ == 0)
        {
            if (source_.type() == CV_32FC1)
            {
                octaves_[0] = source_;
            }
            else
            {
                converted_.create(source_.size(), CV_32FC1);
                cv::Mat into = converted_(region_);
                source_(region_).convertTo(into, CV_32F);
                octaves_[0] = converted_;
            }
            continue;
        }
        octaves_[k].create(side_at(source_.rows, built_), side_at(source_.cols, built_), CV_32FC1);
        cv::Mat into = octaves_[k](region_at(built_));
        pyr_down(octaves_[k - 1](region_at(built_ - 1)), into, rows_);
    }
}

const cv::Mat& ImagePyramid::octave(int o)
{
    compute_up_to(o);
    return octaves_[static_cast<std::size_t>(o)];
}

bool ImagePyramid::covers(int o, const cv::Rect2f& box) const
{
    const cv::Rect r = region_at(o);
    const int width = side_at(source_.cols, o);
    const int height = side_at(source_.rows, o);
    const auto guard = static_cast<float>(guard_px());
    // A side on the image border is exact (the same border rule as the whole image); an inner side is
    // exact from guard_px() in; a bilinear read at x touches floor(x) and floor(x) + 1.
    const bool left = r.x == 0 || box.x >= static_cast<float>(r.x) + guard;
    const bool top = r.y == 0 || box.y >= static_cast<float>(r.y) + guard;
    const bool right =
        r.x + r.width == width || box.x + box.width + 1 <= static_cast<float>(r.x + r.width) - guard;
    const bool bottom =
        r.y + r.height == height || box.y + box.height + 1 <= static_cast<float>(r.y + r.height) - guard;
    return left && top && right && bottom;
}

bool ImagePyramid::cover(const cv::Rect2f& box, float margin_px)
{
    const int x0 = static_cast<int>(std::floor(box.x - margin_px));
    const int y0 = static_cast<int>(std::floor(box.y - margin_px));
    const int x1 = static_cast<int>(std::ceil(box.x + box.width + margin_px));
    const int y1 = static_cast<int>(std::ceil(box.y + box.height + margin_px));
    const cv::Rect wanted = cv::Rect(x0, y0, x1 - x0, y1 - y0) & cv::Rect(0, 0, source_.cols, source_.rows);
    if ((wanted & region_) == wanted)
    {
        return false;
    }
    set_region(wanted | region_);
    built_ = 0;
    return true;
}

namespace
{

// Reflect-101 (dcb|abcd|cba) of an index into [0, n).
int reflect_101(int i, int n)
{
    if (n == 1)
    {
        return 0;
    }
    while (i < 0 || i >= n)
    {
        i = i < 0 ? -i : 2 * n - 2 - i;
    }
    return i;
}

} // namespace

void pyr_down(const cv::Mat& src, cv::Mat& dst, std::vector<float>& rows)
{
    const int sw = src.cols, sh = src.rows, dw = dst.cols, dh = dst.rows;
    if (src.type() != CV_32FC1 || dst.type() != CV_32FC1 || dw != (sw + 1) / 2 || dh != (sh + 1) / 2)
    {
        throw Error("pyr_down needs CV_32FC1 images, the destination of half the size (rounded up)");
    }
    // Horizontal pass: every source row filtered at the even columns, as cv::pyrDown's row step
    // (s0 * 6 + (s-1 + s1) * 4 + s-2 + s2).
    const auto needed = static_cast<std::size_t>(sh) * static_cast<std::size_t>(dw);
    if (rows.size() < needed)
    {
        rows.resize(needed);
    }
    for (int y = 0; y < sh; ++y)
    {
        const float* s = src.ptr<float>(y);
        float* out = rows.data() + static_cast<std::ptrdiff_t>(y) * dw;
        const auto at_border = [&](int x)
        {
            const int c = 2 * x;
            out[x] = s[reflect_101(c, sw)] * 6 + (s[reflect_101(c - 1, sw)] + s[reflect_101(c + 1, sw)]) * 4 +
                     s[reflect_101(c - 2, sw)] + s[reflect_101(c + 2, sw)];
        };
        const int inner_end = std::min(dw, std::max(1, (sw - 1) / 2)); // x < inner_end: 2x + 2 < sw
        at_border(0);
        for (int x = 1; x < inner_end; ++x)
        {
            const float* c = s + 2 * x;
            out[x] = c[0] * 6 + (c[-1] + c[1]) * 4 + c[-2] + c[2];
        }
        for (int x = std::max(1, inner_end); x < dw; ++x)
        {
            at_border(x);
        }
    }
    // Vertical pass over the filtered rows, scaled by 1 / 256.
    for (int y = 0; y < dh; ++y)
    {
        const int c = 2 * y;
        const float* r0 = rows.data() + static_cast<std::ptrdiff_t>(reflect_101(c - 2, sh)) * dw;
        const float* r1 = rows.data() + static_cast<std::ptrdiff_t>(reflect_101(c - 1, sh)) * dw;
        const float* r2 = rows.data() + static_cast<std::ptrdiff_t>(reflect_101(c, sh)) * dw;
        const float* r3 = rows.data() + static_cast<std::ptrdiff_t>(reflect_101(c + 1, sh)) * dw;
        const float* r4 = rows.data() + static_cast<std::ptrdiff_t>(reflect_101(c + 2, sh)) * dw;
        float* out = dst.ptr<float>(y);
        for (int x = 0; x < dw; ++x)
        {
            out[x] = (r2[x] * 6 + (r1[x] + r3[x]) * 4 + r0[x] + r4[x]) * (1.0f / 256);
        }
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

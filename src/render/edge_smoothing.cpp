#include "render/edge_smoothing.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>

namespace facedrive::render
{
namespace
{

struct Colour
{
    float b, g, r;
};

Colour operator+(Colour a, Colour c)
{
    return {a.b + c.b, a.g + c.g, a.r + c.r};
}
Colour operator*(float s, Colour c)
{
    return {s * c.b, s * c.g, s * c.r};
}

float luma_of(Colour c)
{
    return (0.114f * c.b + 0.587f * c.g + 0.299f * c.r) * (1.0f / 255.0f);
}

// Bilinear sample of `bgr` at (x, y) in pixel units (pixel centres at integers), clamped to the image.
Colour sample(const cv::Mat& bgr, float x, float y)
{
    x = std::clamp(x, 0.0f, static_cast<float>(bgr.cols - 1));
    y = std::clamp(y, 0.0f, static_cast<float>(bgr.rows - 1));
    const int x0 = static_cast<int>(x);
    const int y0 = static_cast<int>(y);
    const int x1 = std::min(x0 + 1, bgr.cols - 1);
    const int y1 = std::min(y0 + 1, bgr.rows - 1);
    const float fx = x - static_cast<float>(x0);
    const float fy = y - static_cast<float>(y0);
    const auto* top = bgr.ptr<std::uint8_t>(y0);
    const auto* bottom = bgr.ptr<std::uint8_t>(y1);
    const float w00 = (1 - fx) * (1 - fy), w10 = fx * (1 - fy), w01 = (1 - fx) * fy, w11 = fx * fy;
    Colour c{};
    float* channel = &c.b;
    for (int k = 0; k < 3; ++k)
    {
        channel[k] = w00 * top[3 * x0 + k] + w10 * top[3 * x1 + k] + w01 * bottom[3 * x0 + k] +
                     w11 * bottom[3 * x1 + k];
    }
    return c;
}

std::uint8_t to_byte(float v)
{
    return static_cast<std::uint8_t>(std::clamp(v + 0.5f, 0.0f, 255.0f));
}

} // namespace

void EdgeSmoother::apply(const cv::Mat& bgr, cv::Mat& out)
{
    if (bgr.type() != CV_8UC3 || bgr.empty())
    {
        throw Error("edge smoothing needs an 8-bit BGR image");
    }
    if (out.data == bgr.data)
    {
        throw Error("edge smoothing cannot work in place");
    }
    luma_.create(bgr.rows, bgr.cols, CV_32FC1);
    for (int y = 0; y < bgr.rows; ++y)
    {
        const auto* row = bgr.ptr<std::uint8_t>(y);
        float* luma = luma_.ptr<float>(y);
        for (int x = 0; x < bgr.cols; ++x)
        {
            luma[x] = luma_of({static_cast<float>(row[3 * x]), static_cast<float>(row[3 * x + 1]),
                               static_cast<float>(row[3 * x + 2])});
        }
    }
    bgr.copyTo(out);
    const auto& o = options_;
    for (int y = 1; y + 1 < bgr.rows; ++y)
    {
        const float* up = luma_.ptr<float>(y - 1);
        const float* row = luma_.ptr<float>(y);
        const float* down = luma_.ptr<float>(y + 1);
        auto* target = out.ptr<std::uint8_t>(y);
        for (int x = 1; x + 1 < bgr.cols; ++x)
        {
            const float m = row[x], n = up[x], s = down[x], w = row[x - 1], e = row[x + 1];
            const float lo = std::min({m, n, s, w, e});
            const float hi = std::max({m, n, s, w, e});
            if (hi - lo < std::max(o.min_contrast, hi * o.relative_contrast))
            {
                continue; // no edge here: the copy stands
            }
            const float nw = up[x - 1], ne = up[x + 1], sw = down[x - 1], se = down[x + 1];
            // Along the edge (image coordinates, y down): perpendicular to the luma gradient.
            float dx = (nw + ne) - (sw + se);
            float dy = (ne + se) - (nw + sw);
            const float reduce = std::max((nw + ne + sw + se) * (0.25f / 8.0f), 1.0f / 128.0f);
            const float scale = 1.0f / (std::min(std::abs(dx), std::abs(dy)) + reduce);
            dx = std::clamp(dx * scale, -o.max_span, o.max_span);
            dy = std::clamp(dy * scale, -o.max_span, o.max_span);
            const auto fx = static_cast<float>(x), fy = static_cast<float>(y);
            const Colour near = 0.5f * (sample(bgr, fx - dx / 6.0f, fy - dy / 6.0f) +
                                        sample(bgr, fx + dx / 6.0f, fy + dy / 6.0f));
            const Colour wide = 0.5f * near + 0.25f * (sample(bgr, fx - dx * 0.5f, fy - dy * 0.5f) +
                                                       sample(bgr, fx + dx * 0.5f, fy + dy * 0.5f));
            const float wide_luma = luma_of(wide);
            const float lo_all = std::min({lo, nw, ne, sw, se});
            const float hi_all = std::max({hi, nw, ne, sw, se});
            const Colour c = wide_luma < lo_all || wide_luma > hi_all ? near : wide;
            target[3 * x] = to_byte(c.b);
            target[3 * x + 1] = to_byte(c.g);
            target[3 * x + 2] = to_byte(c.r);
        }
    }
}

} // namespace facedrive::render

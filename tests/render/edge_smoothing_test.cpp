// render::EdgeSmoother: a staircase edge gets in-between values along it, flat and gently shaded regions
// stay exactly as they were, and after the first image of a size it allocates nothing.
#include "core/error.hpp"
#include "render/edge_smoothing.hpp"
#include "support/allocation_counter.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

using namespace facedrive;

namespace
{

// A bright half-plane below a shallow line (1 pixel up per 4 across), drawn without anti-aliasing: a
// staircase. `grey` is the dark side's level.
cv::Mat staircase(int grey = 40)
{
    cv::Mat image(48, 64, CV_8UC3, cv::Scalar(grey, grey, grey));
    for (int y = 0; y < image.rows; ++y)
    {
        for (int x = 0; x < image.cols; ++x)
        {
            if (4 * y > x + 64)
            {
                image.at<cv::Vec3b>(y, x) = cv::Vec3b(200, 210, 220);
            }
        }
    }
    return image;
}

int in_between_pixels(const cv::Mat& image, int lo, int hi)
{
    int count = 0;
    for (int y = 0; y < image.rows; ++y)
    {
        for (int x = 0; x < image.cols; ++x)
        {
            const int g = image.at<cv::Vec3b>(y, x)[1];
            count += g > lo + 10 && g < hi - 10 ? 1 : 0;
        }
    }
    return count;
}

TEST(EdgeSmoothing, StaircaseEdgesGetInBetweenValuesAlongTheEdge)
{
    const cv::Mat hard = staircase();
    ASSERT_EQ(in_between_pixels(hard, 40, 210), 0);
    render::EdgeSmoother smoother;
    cv::Mat smooth;
    smoother.apply(hard, smooth);
    ASSERT_EQ(smooth.size(), hard.size());
    ASSERT_EQ(smooth.type(), CV_8UC3);
    // Along a 64-pixel edge most columns get a blended pixel, and only pixels next to the edge change.
    EXPECT_GT(in_between_pixels(smooth, 40, 210), 40);
    cv::Mat changed;
    cv::compare(smooth.reshape(1), hard.reshape(1), changed, cv::CMP_NE);
    for (int y = 0; y < hard.rows; ++y)
    {
        for (int x = 0; x < hard.cols; ++x)
        {
            if (changed.at<uchar>(y, 3 * x) != 0)
            {
                EXPECT_LE(std::abs(4 * y - (x + 64)), 12)
                    << "pixel " << x << "," << y << " is far from the edge";
            }
        }
    }
    // The edge's height per column (how much of the column is bright) steps by a whole pixel every 4
    // columns in the staircase; smoothed, it climbs more evenly (smaller second differences) and stays put.
    auto heights = [](const cv::Mat& image)
    {
        std::vector<double> h(static_cast<std::size_t>(image.cols), 0.0);
        for (int x = 0; x < image.cols; ++x)
        {
            for (int y = 0; y < image.rows; ++y)
            {
                h[static_cast<std::size_t>(x)] += (image.at<cv::Vec3b>(y, x)[1] - 40) / 170.0;
            }
        }
        return h;
    };
    const auto before = heights(hard), after = heights(smooth);
    double rough_before = 0, rough_after = 0, shift = 0;
    for (std::size_t x = 2; x + 2 < before.size(); ++x)
    {
        rough_before += std::abs(before[x + 1] - 2 * before[x] + before[x - 1]);
        rough_after += std::abs(after[x + 1] - 2 * after[x] + after[x - 1]);
        shift += (after[x] - before[x]) / static_cast<double>(before.size() - 4);
    }
    EXPECT_LT(rough_after, 0.6 * rough_before);
    EXPECT_LT(std::abs(shift), 0.25);
}

TEST(EdgeSmoothing, FlatAndGentlyShadedImagesStayExactlyTheSame)
{
    cv::Mat gradient(40, 50, CV_8UC3);
    for (int y = 0; y < gradient.rows; ++y)
    {
        for (int x = 0; x < gradient.cols; ++x)
        {
            gradient.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uchar>(60 + x), static_cast<uchar>(80 + y),
                                                     static_cast<uchar>(100 + (x + y) / 2));
        }
    }
    render::EdgeSmoother smoother;
    cv::Mat out;
    smoother.apply(gradient, out);
    EXPECT_EQ(cv::norm(out, gradient, cv::NORM_INF), 0.0);
}

TEST(EdgeSmoothing, RefusesOtherImagesAndWorkingInPlace)
{
    render::EdgeSmoother smoother;
    cv::Mat image = staircase();
    EXPECT_THROW(smoother.apply(image, image), Error);
    cv::Mat grey(10, 10, CV_8UC1, cv::Scalar(0)), out;
    EXPECT_THROW(smoother.apply(grey, out), Error);
}

TEST(EdgeSmoothing, AllocatesNothingAfterTheFirstImage)
{
    FACEDRIVE_REQUIRE_ALLOCATION_COUNTING();
    render::EdgeSmoother smoother;
    const cv::Mat a = staircase(40), b = staircase(90);
    cv::Mat out;
    smoother.apply(a, out);
    facedrive::testing::AllocationCounter counter;
    smoother.apply(b, out);
    smoother.apply(a, out);
    EXPECT_EQ(counter.count(), 0u);
}

} // namespace

#include "core/error.hpp"
#include "temp_dir.hpp"
#include "track/frame_prefetch.hpp"

#include <fstream>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

namespace facedrive::track
{
namespace
{

// A folder of `count` grey images, image i filled with 10 * i.
std::filesystem::path numbered_images(const std::string& name, int count)
{
    const auto dir = test_util::fresh_dir(name);
    for (int i = 0; i < count; ++i)
    {
        const cv::Mat image(12, 16, CV_8UC1, cv::Scalar(10 * i));
        cv::imwrite((dir / ("frame_" + std::to_string(i) + ".png")).string(), image);
    }
    return dir;
}

// Frames come out in source order with their own pixels, though the ring (2) is smaller than the source.
TEST(FramePrefetcher, DeliversEveryFrameInOrder)
{
    FrameSource source(numbered_images("prefetch_order", 7).string());
    FramePrefetcher frames(source, 0, 2);
    int expected = 0;
    while (const Frame* frame = frames.next())
    {
        EXPECT_EQ(frame->index, expected);
        EXPECT_EQ(frame->gray_u8.at<unsigned char>(5, 5), 10 * expected);
        EXPECT_EQ(frame->gray_f32.at<float>(5, 5), static_cast<float>(10 * expected));
        ++expected;
    }
    EXPECT_EQ(expected, 7);
    EXPECT_EQ(frames.next(), nullptr);
}

TEST(FramePrefetcher, StopsAfterMaxFrames)
{
    FrameSource source(numbered_images("prefetch_max", 6).string());
    FramePrefetcher frames(source, 4);
    int count = 0;
    while (frames.next() != nullptr)
    {
        ++count;
    }
    EXPECT_EQ(count, 4);
}

// A frame the source cannot read: the frames before it, then the source's Error from next().
TEST(FramePrefetcher, RethrowsTheSourcesError)
{
    const auto dir = numbered_images("prefetch_error", 3);
    std::ofstream(dir / "frame_9.png") << "not a png";
    FrameSource source(dir.string());
    FramePrefetcher frames(source);
    for (int i = 0; i < 3; ++i)
    {
        ASSERT_NE(frames.next(), nullptr) << i;
    }
    EXPECT_THROW((void)frames.next(), Error);
}

// Stopping early (the consumer is done) joins the decoder wherever it is.
TEST(FramePrefetcher, StopsEarly)
{
    FrameSource source(numbered_images("prefetch_stop", 8).string());
    FramePrefetcher frames(source, 0, 2);
    ASSERT_NE(frames.next(), nullptr);
    frames.stop();
    EXPECT_EQ(frames.next(), nullptr);
}

} // namespace
} // namespace facedrive::track

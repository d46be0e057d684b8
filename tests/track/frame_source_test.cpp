#include "core/error.hpp"
#include "temp_dir.hpp"
#include "track/frame_source.hpp"

#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace fs = std::filesystem;
using namespace facedrive;
using namespace facedrive::track;
using test_util::fresh_dir;

namespace
{

cv::Mat numbered_image(int i, cv::Size size = {64, 48})
{
    return cv::Mat(size, CV_8UC3, cv::Scalar(10 * i, 10 * i, 10 * i));
}
} // namespace

TEST(FrameSource, FolderOfImagesInNameOrderEachIndependent)
{
    const auto dir = fresh_dir("folder");
    for (int i : {2, 0, 1})
    {
        cv::imwrite((dir / ("img" + std::to_string(i) + ".png")).string(), numbered_image(i + 1));
    }
    std::ofstream(dir / "notes.txt") << "not an image";
    FrameSource source(dir.string());
    EXPECT_EQ(source.kind(), SourceKind::ImageFolder);
    EXPECT_TRUE(source.independent_frames());
    EXPECT_EQ(source.frame_count_hint(), 3u);
    Frame frame;
    for (int i = 0; i < 3; ++i)
    {
        ASSERT_TRUE(source.next(frame));
        EXPECT_EQ(frame.index, i);
        EXPECT_EQ(frame.source.value(), "img" + std::to_string(i) + ".png");
        EXPECT_FALSE(frame.time_s.has_value());
        ASSERT_EQ(frame.gray_f32.type(), CV_32FC1);
        ASSERT_EQ(frame.gray_u8.type(), CV_8UC1);
        EXPECT_FLOAT_EQ(frame.gray_f32.at<float>(3, 3), 10.0f * (i + 1));
        EXPECT_EQ(frame.bgr.type(), CV_8UC3);
    }
    EXPECT_FALSE(source.next(frame));
}

TEST(FrameSource, SingleImage)
{
    const auto dir = fresh_dir("single");
    const auto path = dir / "face.JPG";
    cv::imwrite(path.string(), numbered_image(5));
    FrameSource source(path.string());
    EXPECT_EQ(source.kind(), SourceKind::Image);
    Frame frame;
    ASSERT_TRUE(source.next(frame));
    EXPECT_EQ(frame.source.value(), "face.JPG");
    EXPECT_FALSE(source.next(frame));
}

TEST(FrameSource, VideoFileWithTimesAndReusedBuffers)
{
    const auto dir = fresh_dir("video");
    const auto path = dir / "clip.avi";
    {
        cv::VideoWriter writer(path.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0, {64, 48});
        ASSERT_TRUE(writer.isOpened());
        for (int i = 0; i < 5; ++i)
        {
            writer.write(numbered_image(i * 4));
        }
    }
    FrameSource source(path.string());
    EXPECT_EQ(source.kind(), SourceKind::Video);
    EXPECT_FALSE(source.independent_frames());
    EXPECT_DOUBLE_EQ(source.frame_rate(), 10.0);
    Frame frame;
    ASSERT_TRUE(source.next(frame));
    const float* const buffer = frame.gray_f32.ptr<float>();
    int n = 1;
    while (source.next(frame))
    {
        EXPECT_EQ(frame.gray_f32.ptr<float>(), buffer) << "the float buffer is reused";
        EXPECT_NEAR(frame.time_s.value(), n / 10.0, 1e-9);
        EXPECT_FALSE(frame.source.has_value());
        ++n;
    }
    EXPECT_EQ(n, 5);
}

TEST(FrameSource, BadInputsSayWhatIsWrong)
{
    const auto dir = fresh_dir("bad");
    EXPECT_THROW(FrameSource((dir / "missing.mp4").string()), Error);
    EXPECT_THROW(FrameSource(dir.string()), Error) << "empty folder";
    std::ofstream(dir / "junk.mp4") << "not a video";
    EXPECT_THROW(FrameSource((dir / "junk.mp4").string()), Error);
    try
    {
        FrameSource source("camera:x");
        FAIL();
    }
    catch (const Error& e)
    {
        EXPECT_NE(std::string(e.what()).find("camera:N"), std::string::npos) << e.what();
    }
}

#include "core/error.hpp"
#include "temp_dir.hpp"
#include "track/frame_source.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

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

namespace
{
// A 40-frame MJPG AVI of noise (each frame its own JPEG), as bytes.
std::string noisy_mjpg_video(const fs::path& path, int frames = 40)
{
    cv::VideoWriter writer(path.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25.0, {64, 48});
    cv::RNG rng(5);
    for (int i = 0; i < frames; ++i)
    {
        cv::Mat image(48, 64, CV_8UC3);
        rng.fill(image, cv::RNG::UNIFORM, 0, 255);
        writer.write(image);
    }
    writer.release();
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const fs::path& path, const std::string& bytes)
{
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

std::size_t read_all(FrameSource& source)
{
    Frame frame;
    std::size_t n = 0;
    while (source.next(frame))
    {
        EXPECT_EQ(frame.index, static_cast<int>(n));
        ++n;
    }
    return n;
}
} // namespace

TEST(FrameSource, IntactVideoReportsNoDamage)
{
    const auto dir = fresh_dir("intact_video");
    (void)noisy_mjpg_video(dir / "in.avi");
    FrameSource source((dir / "in.avi").string());
    EXPECT_EQ(read_all(source), 40u);
    EXPECT_EQ(source.missing_frames(), 0u);
    EXPECT_FALSE(source.ended_early());
}

TEST(FrameSource, TruncatedVideoEndsEarlyAndSaysSo)
{
    const auto dir = fresh_dir("truncated_video");
    const std::string bytes = noisy_mjpg_video(dir / "in.avi");
    write_bytes(dir / "cut.avi", bytes.substr(0, bytes.size() / 2));
    FrameSource source((dir / "cut.avi").string());
    EXPECT_EQ(source.frame_count_hint(), 40u) << "the AVI header still announces 40 frames";
    const std::size_t frames = read_all(source);
    EXPECT_GT(frames, 5u);
    EXPECT_LT(frames, 30u);
    EXPECT_TRUE(source.ended_early());
}

TEST(FrameSource, CorruptFramesMidStreamAreSkippedAndCounted)
{
    const auto dir = fresh_dir("corrupt_video");
    std::string bytes = noisy_mjpg_video(dir / "in.avi");
    // Wipe frames 10, 11 and 12 (every byte of their JPEG data, markers included): undecodable.
    std::size_t at = 0;
    for (int frame = 0; frame <= 12; ++frame)
    {
        at = bytes.find("\xff\xd8\xff", at);
        ASSERT_NE(at, std::string::npos);
        const std::size_t end = bytes.find("\xff\xd9", at);
        ASSERT_NE(end, std::string::npos);
        if (frame >= 10)
        {
            std::fill(bytes.begin() + static_cast<std::ptrdiff_t>(at),
                      bytes.begin() + static_cast<std::ptrdiff_t>(end + 2), '\0');
        }
        at = end + 2;
    }
    write_bytes(dir / "corrupt.avi", bytes);
    FrameSource source((dir / "corrupt.avi").string());
    const std::size_t frames = read_all(source);
    EXPECT_GE(frames, 30u) << "decoding goes on after the damage";
    EXPECT_LT(frames, 40u);
    EXPECT_TRUE(source.missing_frames() > 0 || source.ended_early())
        << frames << " frames read, damage not reported";
    EXPECT_EQ(frames + source.missing_frames(), 40u);
}

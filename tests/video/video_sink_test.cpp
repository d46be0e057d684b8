// video::VideoSink (FFmpeg's libraries, libx264): the file appears only on finish() and holds every frame,
// decodes close to what was written, and every failure (folder, extension, size, no frames, a file that
// does not read back whole) is an Error naming the file that leaves nothing behind.
#include "core/error.hpp"
#include "video/video_sink.hpp"

#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

using namespace facedrive;

namespace
{
namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name)
{
    const auto dir =
        fs::temp_directory_path() / ("facedrive_video_sink_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

std::size_t file_count(const fs::path& dir)
{
    return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

// A smooth moving picture with a sharp edge (what the encoder must keep): frame `i` of 64x48.
cv::Mat test_frame(int i)
{
    cv::Mat frame(48, 64, CV_8UC3);
    for (int y = 0; y < frame.rows; ++y)
    {
        for (int x = 0; x < frame.cols; ++x)
        {
            frame.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uchar>(2 * x + 3 * i),
                                                  static_cast<uchar>(4 * y), static_cast<uchar>(120 + i));
        }
    }
    cv::circle(frame, cv::Point(20 + 2 * i, 24), 9, cv::Scalar(250, 250, 250), cv::FILLED, cv::LINE_AA);
    return frame;
}

std::string error_of(const std::function<void()>& action)
{
    try
    {
        action();
    }
    catch (const Error& e)
    {
        return e.what();
    }
    return "";
}

TEST(VideoSink, WritesEveryFrameAtomicallyAndDecodesCloseToTheInput)
{
    const auto dir = fresh_dir("frames");
    const auto path = dir / "out.mp4";
    constexpr int frames = 7;
    {
        video::VideoSink sink(path, cv::Size(64, 48));
        EXPECT_EQ(sink.codec().rfind("libx264", 0), 0u) << sink.codec();
        for (int i = 0; i < frames; ++i)
        {
            sink.write(test_frame(i));
        }
        EXPECT_FALSE(fs::exists(path)); // not before finish()
        EXPECT_THROW(sink.write(cv::Mat(10, 10, CV_8UC3)), Error);
        EXPECT_THROW(sink.write(cv::Mat(48, 64, CV_8UC1)), Error);
        EXPECT_EQ(sink.frames_written(), static_cast<std::size_t>(frames));
        sink.finish();
    }
    ASSERT_TRUE(fs::exists(path));
    EXPECT_EQ(file_count(dir), 1u); // no temporary left beside it
    EXPECT_EQ(video::count_video_frames(path), static_cast<std::size_t>(frames));
    cv::VideoCapture capture(path.string(), cv::CAP_FFMPEG);
    cv::Mat decoded;
    int read = 0;
    while (capture.read(decoded))
    {
        ASSERT_EQ(decoded.size(), cv::Size(64, 48));
        // Same picture, in order (the moving disc): a frame's PSNR against its own input beats any other's.
        const double own = cv::PSNR(decoded, test_frame(read));
        EXPECT_GT(own, 32.0) << "frame " << read;
        EXPECT_GT(own, cv::PSNR(decoded, test_frame((read + 3) % frames)) + 3.0) << "frame " << read;
        ++read;
    }
    EXPECT_EQ(read, frames);
}

TEST(VideoSink, MpegFourPartTwoWhenAskedAndTheFrameRateIsKept)
{
    const auto dir = fresh_dir("mpeg4");
    const auto path = dir / "out.avi";
    {
        video::VideoSink sink(path, cv::Size(64, 48),
                              {.frames_per_second = 10.0, .codecs = {"no-such-codec", "mpeg4"}});
        EXPECT_EQ(sink.codec(), "mpeg4");
        for (int i = 0; i < 4; ++i)
        {
            sink.write(test_frame(i));
        }
        sink.finish();
    }
    EXPECT_EQ(video::count_video_frames(path), 4u);
    cv::VideoCapture capture(path.string(), cv::CAP_FFMPEG);
    EXPECT_NEAR(capture.get(cv::CAP_PROP_FPS), 10.0, 1e-6);
}

TEST(VideoSink, BadOutputsAreClearErrorsThatLeaveNoFile)
{
    const auto dir = fresh_dir("bad");
    // A folder that cannot be made (a file stands where it would go).
    std::ofstream(dir / "file") << "x";
    const auto under_a_file = dir / "file" / "out.mp4";
    std::string message = error_of([&] { video::VideoSink sink(under_a_file, cv::Size(64, 48)); });
    EXPECT_NE(message.find(under_a_file.string()), std::string::npos) << message;

    const auto unknown = dir / "out.nosuchcontainer";
    message = error_of([&] { video::VideoSink sink(unknown, cv::Size(64, 48)); });
    EXPECT_NE(message.find(".nosuchcontainer"), std::string::npos) << message;

    message = error_of([&] { video::VideoSink sink(dir / "odd.mp4", cv::Size(63, 48)); });
    EXPECT_NE(message.find("63x48"), std::string::npos) << message;

    message = error_of(
        [&] { video::VideoSink sink(dir / "none.mp4", cv::Size(64, 48), {.codecs = {"no-such-codec"}}); });
    EXPECT_NE(message.find("no-such-codec"), std::string::npos) << message;

    message = error_of(
        [&]
        {
            video::VideoSink sink(dir / "empty.mp4", cv::Size(64, 48));
            sink.finish();
        });
    EXPECT_NE(message.find("no frames"), std::string::npos) << message;

    // Abandoned without finish(): nothing stays.
    {
        video::VideoSink sink(dir / "abandoned.mp4", cv::Size(64, 48));
        sink.write(test_frame(0));
    }
    EXPECT_EQ(file_count(dir), 1u); // only "file"
}

TEST(VideoSink, FileSizeLimitFailsTheWriteOrTheReadBackAndLeavesNoFile)
{
    const auto dir = fresh_dir("limit");
    const auto path = dir / "big.mp4";
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0)
    {
        ::signal(SIGXFSZ, SIG_IGN);
        const rlimit limit{8 * 1024, 8 * 1024}; // far below 200 frames of noise
        ::setrlimit(RLIMIT_FSIZE, &limit);
        try
        {
            video::VideoSink sink(path, cv::Size(64, 48));
            cv::Mat noise(48, 64, CV_8UC3);
            for (int i = 0; i < 200; ++i)
            {
                cv::randu(noise, 0, 256);
                sink.write(noise);
            }
            sink.finish();
        }
        catch (const Error& e)
        {
            const std::string message = e.what();
            ::_exit(message.find(path.string()) != std::string::npos ? 3 : 4);
        }
        ::_exit(5);
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
    EXPECT_EQ(WEXITSTATUS(status), 3) << "4: the message does not name the file, 5: no error";
    EXPECT_EQ(file_count(dir), 0u) << "a partial video was left behind";
}

TEST(VideoSink, CountingFramesOfAFileThatIsNoVideoIsAnError)
{
    const auto dir = fresh_dir("count");
    const auto path = dir / "text.mp4";
    std::ofstream(path) << "not a video";
    const std::string message = error_of([&] { (void)video::count_video_frames(path); });
    EXPECT_NE(message.find(path.string()), std::string::npos) << message;
    EXPECT_THROW((void)video::count_video_frames(dir / "missing.mp4"), Error);
}

} // namespace

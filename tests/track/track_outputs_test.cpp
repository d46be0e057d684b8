// The frame loop and its outputs with a scripted tracker step: JSONL lines, the overlay video (read back)
// and the recorded sequence, and One Euro smoothing.
#include "candide/model.hpp"
#include "temp_dir.hpp"
#include "track/one_euro_filter.hpp"
#include "track/track_outputs.hpp"

#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

namespace fs = std::filesystem;
using namespace facedrive;
using namespace facedrive::track;
using test_util::fresh_dir;

namespace
{

// Candide-3's neutral vertices placed as a face about 100 px wide centred in a 160x120 image.
Eigen::Matrix2Xf face_shape(const candide::Model& model)
{
    Eigen::Matrix2Xf s(2, model.vertex_count());
    s.row(0) = model.vertices.row(0).array() * 50.0f + 80.0f;
    s.row(1) = model.vertices.row(1).array() * -50.0f + 60.0f;
    return s;
}

fs::path grey_video(const fs::path& dir, int frames)
{
    const auto path = dir / "in.avi";
    cv::VideoWriter writer(path.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25.0, {160, 120});
    for (int i = 0; i < frames; ++i)
    {
        writer.write(cv::Mat(120, 160, CV_8UC3, cv::Scalar(90, 90, 90)));
    }
    return path;
}
} // namespace

TEST(TrackOutputs, IntegrationLoopWritesPointsOverlayAndSequence)
{
    const candide::Model model = candide::load_default_model();
    const auto dir = fresh_dir("outputs");
    FrameSource source(grey_video(dir, 6).string());

    const std::vector<FrameStatus> script = {FrameStatus::Redetected, FrameStatus::Tracked,
                                             FrameStatus::Lost,       FrameStatus::Lost,
                                             FrameStatus::Redetected, FrameStatus::Tracked};
    TrackedFrame current;
    const TrackStep step = [&](const Frame& frame) -> const TrackedFrame&
    {
        current.status = script[static_cast<std::size_t>(frame.index)];
        current.quality = current.status == FrameStatus::Lost ? 0.1 : 0.9;
        current.shape = current.status == FrameStatus::Lost ? Eigen::Matrix2Xf(2, 0) : face_shape(model);
        current.iterations = 4;
        return current;
    };
    std::vector<RecordedFrame> recorded;
    TrackOutputOptions options;
    options.points = dir / "out.jsonl";
    options.overlay = dir / "out.mp4";
    options.frame_rate = source.frame_rate();
    TrackOutputs outputs(options, model, nullptr,
                         [&](const std::vector<RecordedFrame>& frames, double) { recorded = frames; });
    const TrackRunSummary summary = track_frames(source, step, outputs);

    EXPECT_EQ(summary.frames, 6u);
    EXPECT_EQ(summary.tracked, 2u);
    EXPECT_EQ(summary.redetected, 2u);
    EXPECT_EQ(summary.lost, 2u);
    EXPECT_EQ(summary.lost_episodes, 1u);
    EXPECT_DOUBLE_EQ(summary.mean_iterations, 4.0);

    std::ifstream in(*options.points);
    std::string line;
    int n = 0;
    while (std::getline(in, line))
    {
        const auto j = nlohmann::json::parse(line);
        EXPECT_EQ(j["frame"], n);
        EXPECT_EQ(j["status"], std::string(to_string(script[static_cast<std::size_t>(n)])));
        EXPECT_EQ(j["vertices"].is_null(), script[static_cast<std::size_t>(n)] == FrameStatus::Lost);
        if (!j["vertices"].is_null())
        {
            EXPECT_EQ(j["vertices"].size(), 113u);
        }
        ++n;
    }
    EXPECT_EQ(n, 6);
    ASSERT_EQ(recorded.size(), 6u);
    EXPECT_EQ(recorded[2].shape.cols(), 0);
    EXPECT_EQ(recorded[5].shape.cols(), 113);

    cv::VideoCapture video(options.overlay->string());
    ASSERT_TRUE(video.isOpened()) << "the overlay is a readable H.264 file";
    cv::Mat image;
    int frames = 0;
    while (video.read(image))
    {
        // Tracked frames show green-ish wireframe pixels; lost ones none.
        cv::Mat hsv, green;
        cv::cvtColor(image, hsv, cv::COLOR_BGR2HSV);
        cv::inRange(hsv, cv::Scalar(40, 100, 100), cv::Scalar(80, 255, 255), green);
        const int wire = cv::countNonZero(green(cv::Rect(20, 25, 120, 95)));
        if (script[static_cast<std::size_t>(frames)] == FrameStatus::Tracked)
        {
            EXPECT_GT(wire, 200) << "frame " << frames;
        }
        if (script[static_cast<std::size_t>(frames)] == FrameStatus::Lost)
        {
            EXPECT_EQ(wire, 0) << "frame " << frames;
        }
        ++frames;
    }
    EXPECT_EQ(frames, 6);
    for (const auto& entry : fs::directory_iterator(dir))
    {
        EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << entry.path();
    }
}

TEST(OneEuroFilter, CalmsJitterAndFollowsMotion)
{
    std::mt19937 random(3);
    std::normal_distribution<float> noise(0.0f, 1.0f);
    OneEuroFilter filter;
    double raw_jitter = 0, smooth_jitter = 0;
    float previous_raw = 0, previous_smooth = 0;
    Eigen::ArrayXf value(1);
    for (int i = 0; i < 200; ++i)
    {
        const float raw = 100.0f + noise(random);
        value[0] = raw;
        filter.filter(value, i / 25.0);
        if (i > 50)
        {
            raw_jitter += std::abs(raw - previous_raw);
            smooth_jitter += std::abs(value[0] - previous_smooth);
        }
        previous_raw = raw;
        previous_smooth = value[0];
    }
    EXPECT_LT(smooth_jitter, 0.35 * raw_jitter);

    // A fast ramp (200 px/s) is followed with a lag of a few pixels, not tens.
    filter.reset();
    for (int i = 0; i < 50; ++i)
    {
        value[0] = 8.0f * i;
        filter.filter(value, i / 25.0);
    }
    EXPECT_NEAR(value[0], 8.0f * 49, 12.0f);
}

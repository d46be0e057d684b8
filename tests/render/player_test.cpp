#include "afm/gltf_animation.hpp"
#include "afm/synthetic.hpp"
#include "render/player.hpp"
#include "render/tracked_video.hpp"
#include "video/video_sink.hpp"

#include <fstream>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace facedrive::render
{
namespace
{

std::filesystem::path temp_dir(const std::string& name)
{
    const auto dir = std::filesystem::temp_directory_path() / "facedrive_player_tests" / name;
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

mpeg4::FapSequence short_stream(int frames)
{
    mpeg4::FapSequence sequence;
    sequence.frame_rate = 25.0;
    for (int k = 0; k < frames; ++k)
    {
        mpeg4::FapFrame frame;
        frame.frame_number = k;
        frame.set(mpeg4::FapId{3}, 100.0 * k);
        frame.set(mpeg4::FapId{49}, 5000.0 * k); // head yaw
        frame.set(mpeg4::FapId{61}, 30.0);       // no target in the synthetic model
        sequence.frames.push_back(frame);
    }
    return sequence;
}

TEST(Player, RendersEveryFrameToADirectoryAndReportsMissingFaps)
{
    const afm::FaceModel model = afm::make_synthetic_face_model();
    const auto dir = temp_dir("frames");
    PlayOptions options;
    options.width = 96;
    options.height = 96;
    options.supersample = 1;
    options.contact_sheet = dir / "sheet.png";
    const auto report = play_fap_sequence(model, short_stream(4), dir / "out", options);
    EXPECT_EQ(report.frames, 4u);
    EXPECT_EQ(report.missing_faps, std::vector<int>{61});
    for (int k = 0; k < 4; ++k)
    {
        const cv::Mat image = cv::imread((dir / "out" / cv::format("frame_%05d.png", k)).string());
        ASSERT_FALSE(image.empty()) << k;
        EXPECT_EQ(image.size(), cv::Size(96, 96));
    }
    // The head turns and the jaw target grows: frames differ.
    const cv::Mat first = cv::imread((dir / "out" / "frame_00000.png").string());
    const cv::Mat last = cv::imread((dir / "out" / "frame_00003.png").string());
    EXPECT_GT(cv::norm(first, last, cv::NORM_L1), 0.0);
    EXPECT_FALSE(cv::imread(options.contact_sheet.string()).empty());
}

TEST(Player, ExportedAnimationReloadsWithTheBlendersPoses)
{
    const afm::FaceModel model = afm::make_synthetic_face_model();
    const auto dir = temp_dir("gltf");
    const auto stream = short_stream(6);
    const auto report = export_fap_animation(model, stream, dir / "anim.glb");
    EXPECT_EQ(report.frames, 6u);
    const auto back = afm::read_animated_glb(dir / "anim.glb");
    afm::FapBlender blender(model);
    afm::FapBlender reloaded(back.model);
    Eigen::Matrix3Xf a;
    Eigen::Matrix3Xf b;
    ASSERT_EQ(back.animation.poses.size(), 6u);
    for (std::size_t k = 0; k < 6; ++k)
    {
        blender.apply(blender.pose(stream.frames[k]), a);
        reloaded.apply(back.animation.poses[k], b);
        EXPECT_LE((a - b).cwiseAbs().maxCoeff(), 1e-5f) << k;
    }
}

TEST(Player, SideBySideShowsTheTrackedVideoLeftOfTheHead)
{
    const auto dir = temp_dir("side");
    {
        video::VideoSink sink(dir / "source.mp4", cv::Size(64, 48), {.frames_per_second = 25.0});
        for (int k = 0; k < 3; ++k)
        {
            sink.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(10, 10, 10 + 60 * k)));
        }
        sink.finish();
    }
    {
        std::ofstream jsonl(dir / "track.jsonl");
        jsonl << R"({"frame":0,"status":"redetected","vertices":[[5,5],[50,5],[30,40]]})"
              << "\n"
              << R"({"frame":1,"status":"lost","vertices":null})"
              << "\n";
    }
    auto panel = std::make_shared<TrackedVideoPanel>(dir / "source.mp4", dir / "track.jsonl",
                                                     std::vector<std::array<int, 3>>{{0, 1, 2}});
    const cv::Mat first = panel->frame_at(0.0);
    ASSERT_EQ(first.size(), cv::Size(64, 48));
    // The wireframe is drawn (bright pixels where the source is dark).
    cv::Mat grey;
    cv::cvtColor(first, grey, cv::COLOR_BGR2GRAY);
    double max_value = 0;
    cv::minMaxLoc(grey(cv::Rect(20, 3, 10, 4)), nullptr, &max_value);
    EXPECT_GT(max_value, 100.0);

    PlayOptions options;
    options.width = 96;
    options.height = 96;
    options.supersample = 1;
    options.left_panel = [panel](std::size_t, double t) { return panel->frame_at(t); };
    const auto report =
        play_fap_sequence(afm::make_synthetic_face_model(), short_stream(3), dir / "out", options);
    EXPECT_EQ(report.frames, 3u);
    const cv::Mat image = cv::imread((dir / "out" / "frame_00002.png").string());
    EXPECT_EQ(image.size(), cv::Size(128 + 96, 96)); // 64x48 scaled to height 96, then the head
}

} // namespace
} // namespace facedrive::render

// End-to-end tests of `facedrive live` through the built CLI: a short stretch of the real franck video,
// a small AAM trained on it and a small synthetic head; the side-by-side video must have one frame per
// input frame at the expected size, and a bad input must fail naming it.
#include "aam/model_file.hpp"
#include "aam/training_pipeline.hpp"
#include "afm/gltf_io.hpp"
#include "afm/synthetic.hpp"
#include "cli_run.hpp"
#include "core/assets.hpp"

#include <array>
#include <cstdio>
#include <filesystem>
#include <gtest/gtest.h>
#include <opencv2/videoio.hpp>
#include <sys/wait.h>

namespace facedrive
{
namespace
{
namespace fs = std::filesystem;

using test_util::CliResult;

// `environment`: e.g. "env -u DISPLAY" in front of the command.
CliResult run_live(const std::string& arguments, const std::string& environment = "")
{
    return test_util::run_cli("live " + arguments, environment);
}

class LiveIntegration : public ::testing::Test
{
protected:
    static void SetUpTestSuite()
    {
        dir_ = fs::temp_directory_path() / "facedrive_live_test";
        fs::create_directories(dir_);
        model_ = dir_ / "franck_small.aam";
        aam::PipelineOptions training;
        training.frames = 12;
        training.candidates = 40;
        aam::save_model(aam::train_from_video_auto(asset_path("video/franck.webm"), training), model_);
        head_ = dir_ / "sphere.afm.glb";
        afm::SyntheticModelOptions sphere;
        sphere.rings = 12;
        sphere.segments = 16;
        afm::write_face_model_glb(head_, afm::make_synthetic_face_model(sphere));
    }

    std::string common() const { return "--model '" + model_.string() + "' --head '" + head_.string() + "'"; }

    static inline fs::path dir_, model_, head_;
};

TEST_F(LiveIntegration, WritesOneSideBySideFramePerInputFrame)
{
    const fs::path out = dir_ / "live.mp4";
    fs::remove(out);
    const CliResult r = run_live(common() + " --input '" + asset_path("video/franck.webm").string() +
                                 "' --out '" + out.string() + "' --max-frames 30 --size 200x288");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("frames/s"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("fit"), std::string::npos) << r.output; // per-part timings
    ASSERT_TRUE(fs::exists(out));
    for (const auto& entry : fs::directory_iterator(dir_))
    {
        EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos)
            << "temporary file left behind: " << entry.path();
    }
    cv::VideoCapture video(out.string());
    ASSERT_TRUE(video.isOpened());
    int frames = 0;
    cv::Mat image;
    while (video.read(image))
    {
        EXPECT_EQ(image.rows, 288);
        EXPECT_EQ(image.cols, 360 + 200); // the 360x288 frame beside the 200x288 head
        ++frames;
    }
    EXPECT_EQ(frames, 30);
}

TEST_F(LiveIntegration, ServeStreamsEveryTrackedFrame)
{
    // Streaming only (no window, no video): the server starts, every frame is published once.
    const CliResult r = run_live(common() + " --input '" + asset_path("video/franck.webm").string() +
                                 "' --serve 0 --max-frames 20");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("watch the head at http://127.0.0.1:"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("live: 20 frames published"), std::string::npos) << r.output;
}

TEST_F(LiveIntegration, BadInputFailsNamingIt)
{
    const fs::path out = dir_ / "never.mp4";
    const std::string missing = (dir_ / "no_such_clip.webm").string();
    const CliResult r = run_live(common() + " --input '" + missing + "' --out '" + out.string() + "'");
    EXPECT_NE(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("no_such_clip.webm"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out));
}

TEST_F(LiveIntegration, WindowWithoutDisplayFailsClearly)
{
    const std::string args =
        "--window " + common() + " --input '" + asset_path("video/franck.webm").string() + "' --max-frames 2";
    const CliResult unset = run_live(args, "env -u DISPLAY -u WAYLAND_DISPLAY");
    EXPECT_NE(unset.exit_code, 0) << unset.output;
    EXPECT_NE(unset.output.find("no display"), std::string::npos) << unset.output;
    // A display nobody serves: highgui would abort the process, live must fail with a message instead.
    const CliResult unreachable = run_live(args, "env -u WAYLAND_DISPLAY DISPLAY=:87");
    EXPECT_EQ(unreachable.exit_code, 1) << unreachable.output;
    EXPECT_NE(unreachable.output.find("cannot connect to the display DISPLAY=:87"), std::string::npos)
        << unreachable.output;
}

} // namespace
} // namespace facedrive

// End-to-end tests of `facedrive live` through the built CLI: a short stretch of the real franck video,
// a small AAM trained on it and a small synthetic head; the side-by-side video must have one frame per
// input frame at the expected size, and a bad input must fail naming it.
#include "aam/model_file.hpp"
#include "afm/gltf_io.hpp"
#include "afm/synthetic.hpp"
#include "cli_run.hpp"
#include "core/assets.hpp"
#include "interop/vmc_dump.hpp"
#include "mpeg4/fap_file.hpp"
#include "pipeline/training_pipeline.hpp"

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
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
        pipeline::PipelineOptions training;
        training.frames = 12;
        training.candidates = 40;
        aam::save_model(pipeline::train_from_video_auto(asset_path("video/franck.webm"), training), model_);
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

TEST_F(LiveIntegration, SourceThatStopsDeliveringEndsTheRunCleanly)
{
    // 40 frames of the clip as MJPG, cut off in the middle: the container still announces 40 frames.
    const fs::path whole = dir_ / "clip40.avi";
    {
        cv::VideoCapture in(asset_path("video/franck.webm").string());
        cv::VideoWriter writer(whole.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25.0, {360, 288});
        cv::Mat frame;
        for (int i = 0; i < 40 && in.read(frame); ++i)
        {
            writer.write(frame);
        }
    }
    const fs::path cut = dir_ / "clip_cut.avi";
    fs::copy_file(whole, cut, fs::copy_options::overwrite_existing);
    fs::resize_file(cut, fs::file_size(whole) / 2);
    const fs::path out = dir_ / "cut_live.mp4";
    fs::remove(out);
    const CliResult r =
        run_live(common() + " --input '" + cut.string() + "' --out '" + out.string() + "' --size 200x288");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("stopped delivering frames"), std::string::npos) << r.output;
    cv::VideoCapture video(out.string());
    ASSERT_TRUE(video.isOpened());
    int frames = 0;
    cv::Mat image;
    while (video.read(image))
    {
        ++frames;
    }
    EXPECT_GT(frames, 5);
    EXPECT_LT(frames, 30);
    EXPECT_NE(r.output.find("(" + std::to_string(frames) + " frames"), std::string::npos)
        << "the video holds every frame read: " << r.output;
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

// live --vmc on a short clip against a real receiver (oscdump): every frame's messages arrive, with the
// right addresses and argument types, in order, ending with /VMC/Ext/Blend/Apply.
TEST_F(LiveIntegration, VmcFramesArriveAtOscdump)
{
    test_util::OscDump dump;
    ASSERT_TRUE(dump.start()) << "oscdump (liblo-tools) did not start";
    const int frames = 20;
    const CliResult r =
        run_live(common() + " --input '" + asset_path("video/franck.webm").string() + "' --max-frames " +
                 std::to_string(frames) + " --size 96x96 --vmc 127.0.0.1:" + std::to_string(dump.port()) +
                 " --vmc-arkit");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("frames/s"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(std::to_string(frames) + " frames sent (69 messages each), 0 dropped"),
              std::string::npos)
        << r.output;
    const auto lines = dump.wait_for("/VMC/Ext/Blend/Apply", frames);
    const auto parsed = test_util::parse_vmc_frames(lines);
    ASSERT_EQ(parsed.size(), static_cast<std::size_t>(frames)) << test_util::joined(lines);
    double previous_time = -1;
    for (const auto& f : parsed)
    {
        EXPECT_EQ(f.error, "");
        ASSERT_EQ(f.blend_names.size(), 12u + 52u);
        EXPECT_EQ(f.blend_names.front(), "A");
        EXPECT_EQ(f.blend_names[11], "Fun");
        EXPECT_EQ(f.blend_names.back(), "TongueOut");
        EXPECT_GT(f.time_s, previous_time);
        previous_time = f.time_s;
    }
}

TEST_F(LiveIntegration, VmcNeedsHostAndPort)
{
    const CliResult r = run_live(common() + " --input '" + asset_path("video/franck.webm").string() +
                                 "' --max-frames 2 --vmc localhost");
    EXPECT_NE(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("HOST:PORT"), std::string::npos) << r.output;
}

// track writes only what it is asked for: FAPs and ARKit weights without the JSONL points.
TEST_F(LiveIntegration, TrackWritesFapAndArkitCsvWithoutPoints)
{
    const fs::path fap = dir_ / "only.fap", csv = dir_ / "only.csv",
                   calibration = dir_ / "only.calibration.json";
    const CliResult r = test_util::run_cli(
        "track --model '" + model_.string() + "' --input '" + asset_path("video/franck.webm").string() +
        "' --max-frames 25 --fap '" + fap.string() + "' --arkit-csv '" + csv.string() +
        "' --save-arkit-calibration '" + calibration.string() + "'");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(mpeg4::read_fap_file(fap).sequence.frames.size(), 25u);
    std::ifstream in(csv);
    std::string header;
    std::getline(in, header);
    EXPECT_EQ(header.rfind("Timecode,BlendShapeCount,EyeBlinkLeft,", 0), 0u);
    int rows = 0;
    for (std::string line; std::getline(in, line);)
    {
        ++rows;
    }
    EXPECT_EQ(rows, 25);
    EXPECT_TRUE(fs::exists(calibration));
    const CliResult none = test_util::run_cli("track --model '" + model_.string() + "' --input '" +
                                              asset_path("video/franck.webm").string() + "' --max-frames 2");
    EXPECT_NE(none.exit_code, 0);
    EXPECT_NE(none.output.find("nothing to write"), std::string::npos) << none.output;
}

} // namespace
} // namespace facedrive

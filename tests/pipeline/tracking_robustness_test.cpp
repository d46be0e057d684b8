// Robustness (issue 5): a clip from franck.webm with frames blanked and a stretch cut out goes through the
// whole `track` run; blank frames must be reported lost (no shape), tracking must come back right after
// them, and the jump over the cut must be tracked or re-detected at once.
#include "aam/model_file.hpp"
#include "core/assets.hpp"
#include "pipeline/training_pipeline.hpp"
#include "track/temp_dir.hpp"
#include "track/track_run.hpp"

#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>
#include <string>

namespace fs = std::filesystem;
using namespace facedrive;
using namespace facedrive::track;

namespace
{
enum class Kind
{
    Face,
    Blank
};

struct Clip
{
    fs::path path;
    std::vector<Kind> kinds;
    int cut_at = 0; // first frame after the cut
};

// Original frames 0-64, 5 grey frames in place of 40-44, then the clip jumps from 64 to 100 (36 frames cut
// out: the head moved), 3 black frames, and 100-139 again.
Clip make_clip(const fs::path& dir)
{
    cv::VideoCapture video(asset_path("video/franck.webm").string());
    std::vector<cv::Mat> original;
    cv::Mat bgr;
    while (original.size() < 140 && video.read(bgr))
    {
        original.push_back(bgr.clone());
    }
    Clip clip;
    clip.path = dir / "blanked.avi";
    cv::VideoWriter writer(clip.path.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25.0,
                           original.front().size());
    const auto put = [&](const cv::Mat& image, Kind kind)
    {
        writer.write(image);
        clip.kinds.push_back(kind);
    };
    const cv::Mat grey(original.front().size(), CV_8UC3, cv::Scalar(128, 128, 128));
    const cv::Mat black(original.front().size(), CV_8UC3, cv::Scalar(0, 0, 0));
    for (int i = 0; i < 65; ++i)
    {
        put(i >= 40 && i < 45 ? grey : original[static_cast<std::size_t>(i)],
            i >= 40 && i < 45 ? Kind::Blank : Kind::Face);
    }
    clip.cut_at = static_cast<int>(clip.kinds.size());
    put(original[100], Kind::Face);
    for (int i = 0; i < 3; ++i)
    {
        put(black, Kind::Blank);
    }
    for (int i = 101; i < 140; ++i)
    {
        put(original[static_cast<std::size_t>(i)], Kind::Face);
    }
    return clip;
}
} // namespace

TEST(TrackingRobustness, IntegrationBlankedAndCutClipIsLostThenRecovers)
{
    const fs::path dir = test_util::fresh_dir("robustness");
    const Clip clip = make_clip(dir);

    // A small model of the same person: 20 frames chosen from 60 spread over the whole video (automatic
    // dlib annotation).
    pipeline::PipelineOptions training;
    training.frames = 20;
    training.candidates = 60;
    const fs::path model = dir / "franck_small.aam";
    aam::save_model(pipeline::train_from_video_auto(asset_path("video/franck.webm"), training), model);

    TrackRunOptions options;
    options.model = model;
    options.input = clip.path.string();
    options.points = dir / "points.jsonl";
    options.fap = dir / "out.fap";
    const TrackRunSummary summary = run_track(options);
    ASSERT_EQ(summary.frames, clip.kinds.size());

    std::ifstream in(*options.points);
    std::vector<std::string> status;
    std::string line;
    while (std::getline(in, line))
    {
        const auto j = nlohmann::json::parse(line);
        status.push_back(j["status"].get<std::string>());
        EXPECT_EQ(j["vertices"].is_null(), status.back() == "lost") << "frame " << status.size() - 1;
    }
    ASSERT_EQ(status.size(), clip.kinds.size());

    int face_lost = 0;
    for (std::size_t i = 0; i < status.size(); ++i)
    {
        if (clip.kinds[i] == Kind::Blank)
        {
            EXPECT_EQ(status[i], "lost") << "blank frame " << i << " must be lost";
            continue;
        }
        face_lost += status[i] == "lost" ? 1 : 0;
        // Right after a blank run the face is found again by detection (at most one frame late).
        if (i > 0 && clip.kinds[i - 1] == Kind::Blank)
        {
            EXPECT_TRUE(status[i] == "redetected" || status[i + 1] == "redetected") << "frame " << i;
            EXPECT_NE(status[i + 2], "lost") << "frame " << i + 2;
        }
    }
    EXPECT_NE(status[static_cast<std::size_t>(clip.cut_at)], "lost") << "the frame after the cut";
    EXPECT_LE(face_lost, 2) << "face frames reported lost";
    EXPECT_EQ(summary.lost_episodes, 2u);

    // The FAP stream says which frames were held.
    std::ifstream fap(*options.fap);
    std::string header((std::istreambuf_iterator<char>(fap)), {});
    EXPECT_NE(header.find("lost frames hold the previous values"), std::string::npos);
    EXPECT_NE(header.find("40-44"), std::string::npos);
}

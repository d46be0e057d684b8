// The --fap stream around the encoder: lost frames hold the previous values and are listed in the header,
// the neutral choice is validated.
#include "candide/fdp_map.hpp"
#include "candide/model.hpp"
#include "core/error.hpp"
#include "track/fap_stream.hpp"
#include "track/track.hpp"

#include <gtest/gtest.h>

using namespace facedrive;
using namespace facedrive::track;

namespace
{
// Candide-3's neutral face, 100 px wide, with the jaw vertices below the mouth moved down by `jaw_px`.
Eigen::Matrix2Xf face(const candide::Model& model, float jaw_px)
{
    Eigen::Matrix2Xf s(2, model.vertex_count());
    s.row(0) = model.vertices.row(0).array() * 50.0f + 160.0f;
    s.row(1) = model.vertices.row(1).array() * -50.0f + 120.0f;
    for (int i = 0; i < model.vertex_count(); ++i)
    {
        if (model.vertices(1, i) < -0.6f)
        {
            s(1, i) += jaw_px;
        }
    }
    return s;
}
} // namespace

TEST(FapStream, FrameRanges)
{
    EXPECT_EQ(frame_ranges({}), "");
    EXPECT_EQ(frame_ranges({4}), "4");
    EXPECT_EQ(frame_ranges({3, 4, 5, 7, 9, 10}), "3-5, 7, 9-10");
}

TEST(FapStream, IntegrationLostFramesHoldPreviousValues)
{
    const auto model = candide::load_default_model();
    const auto fdp = candide::load_default_fdp_map();
    std::vector<RecordedFrame> frames;
    const float jaw[] = {0, 0, 6, 6, 6, 6};
    for (int i = 0; i < 6; ++i)
    {
        const bool lost = i == 0 || i == 3 || i == 4;
        frames.push_back({i, lost ? FrameStatus::Lost : FrameStatus::Tracked, 0.9,
                          lost ? Eigen::Matrix2Xf(2, 0) : face(model, jaw[i])});
    }
    FapStreamOptions options;
    options.neutral = "1";
    options.frame_rate = 30;
    const mpeg4::FapSequence seq = encode_fap_stream(frames, model, fdp, options);
    ASSERT_EQ(seq.frames.size(), 6u);
    EXPECT_DOUBLE_EQ(seq.frame_rate, 30.0);
    const mpeg4::FapId open_jaw{3};
    EXPECT_EQ(seq.frames[0].value(open_jaw), 0.0) << "before the first good frame: the neutral face";
    EXPECT_TRUE(seq.frames[0].has(open_jaw));
    EXPECT_NEAR(seq.frames[1].value(open_jaw), 0.0, 2.0) << "frame 1 is the neutral";
    EXPECT_GT(seq.frames[2].value(open_jaw), 50.0) << "the jaw dropped";
    EXPECT_EQ(seq.frames[3].value(open_jaw), seq.frames[2].value(open_jaw)) << "lost: held";
    EXPECT_EQ(seq.frames[4].frame_number, 4);
    bool listed = false;
    for (const auto& c : seq.comments)
    {
        listed = listed || c.find("0, 3-4") != std::string::npos;
    }
    EXPECT_TRUE(listed);

    options.neutral = "3";
    EXPECT_THROW((void)encode_fap_stream(frames, model, fdp, options), Error) << "a lost neutral frame";
    options.neutral = "17";
    EXPECT_THROW((void)encode_fap_stream(frames, model, fdp, options), Error);
    options.neutral = "auto";
    EXPECT_NO_THROW((void)encode_fap_stream(frames, model, fdp, options));
    options.neutral = "first";
    EXPECT_THROW((void)encode_fap_stream(frames, model, fdp, options), Error);
    EXPECT_THROW(check_neutral_option("-3"), Error);
    EXPECT_NO_THROW(check_neutral_option("mean"));
    EXPECT_NO_THROW(check_neutral_option(""));
}

// The default neutral (auto) comes from the tracked frames only: a lost frame that still carries a wide
// open jaw does not move it, and a face whose mouth is closed most of the time encodes to ~0 at rest and
// > 0 when the jaw drops. With the mean shape the same person at rest is not at 0 (a face 100 px wide
// drawn from the mean shape is the mean shape, so here only the jaw drop shows; the offset on real faces
// is the person's anatomy, docs/fap-encoding.md).
TEST(FapStream, IntegrationAutoNeutralIgnoresLostFrames)
{
    const auto model = candide::load_default_model();
    const auto fdp = candide::load_default_fdp_map();
    std::vector<RecordedFrame> frames;
    const float jaw[] = {3, 3, 3, 9, 3, 3, 3, 3, 9, 3};
    for (int i = 0; i < 10; ++i)
    {
        frames.push_back({i, FrameStatus::Tracked, 0.9, face(model, jaw[i])});
    }
    frames.push_back({10, FrameStatus::Lost, 0.1, face(model, 30)});
    const FapStreamOptions options; // default: auto
    EXPECT_EQ(options.neutral, "auto");
    const mpeg4::FapSequence seq = encode_fap_stream(frames, model, fdp, options);
    const mpeg4::FapId open_jaw{3};
    EXPECT_NEAR(seq.frames[0].value(open_jaw), 0.0, 2.0) << "the usual (closed) jaw is the neutral";
    EXPECT_GT(seq.frames[3].value(open_jaw), 50.0);
    EXPECT_EQ(seq.frames[10].value(open_jaw), seq.frames[9].value(open_jaw)) << "lost: held, not used";
    bool said = false;
    for (const auto& c : seq.comments)
    {
        said = said || c.find("neutral: auto") != std::string::npos;
    }
    EXPECT_TRUE(said);

    FapStreamOptions mean = options;
    mean.neutral = "mean";
    const mpeg4::FapSequence against_mean = encode_fap_stream(frames, model, fdp, mean);
    EXPECT_GT(against_mean.frames[0].value(open_jaw), 20.0) << "3 px below the mean shape's jaw";
}

TEST(FapStream, IntegrationIrisesGiveGazeFapsAndBlinksHold)
{
    const auto model = candide::load_default_model();
    const auto fdp = candide::load_default_fdp_map();
    const auto pupil = [&](const Eigen::Matrix2Xf& shape, const char* name)
    { return *fdp.position_2d(name, shape); };
    std::vector<RecordedFrame> frames;
    // Both irises at Candide's pupils, except frames 4-6 looking to the image's right (the face's left) and
    // frame 8, a blink (closed) with the iris estimate thrown far off.
    for (int i = 0; i < 12; ++i)
    {
        RecordedFrame f{i, FrameStatus::Tracked, 0.9, face(model, 0)};
        f.has_irises = true;
        for (int e = 0; e < 2; ++e)
        {
            IrisObservation& iris = f.irises[static_cast<std::size_t>(e)];
            iris.found = iris.open = true;
            iris.openness = 0.3f;
            iris.contrast = 0.4f;
            iris.centre_px = pupil(f.shape, e == 0 ? "3.5" : "3.6");
            if (i >= 4 && i <= 6)
            {
                iris.centre_px.x() += 4;
            }
            if (i == 8)
            {
                iris.open = false;
                iris.centre_px.y() += 10;
            }
        }
        frames.push_back(f);
    }
    FapStreamOptions options;
    const mpeg4::FapSequence seq = encode_fap_stream(frames, model, fdp, options);
    ASSERT_EQ(seq.frames.size(), frames.size());
    for (const auto& f : seq.frames)
    {
        for (const int fap : {23, 24, 25, 26})
        {
            EXPECT_TRUE(f.has(mpeg4::FapId{fap})) << "frame " << f.frame_number << " FAP " << fap;
        }
    }
    EXPECT_NEAR(seq.frames[1].value(mpeg4::FapId{23}), 0, 200) << "straight ahead is the usual gaze";
    EXPECT_GT(seq.frames[5].value(mpeg4::FapId{23}), 5000) << "yaw > 0: the face's own left";
    EXPECT_GT(seq.frames[5].value(mpeg4::FapId{24}), 5000);
    EXPECT_EQ(seq.frames[8].value(mpeg4::FapId{25}), seq.frames[7].value(mpeg4::FapId{25})) << "blink holds";
    EXPECT_EQ(seq.frames[8].value(mpeg4::FapId{26}), seq.frames[7].value(mpeg4::FapId{26}));

    options.gaze = false;
    EXPECT_FALSE(encode_fap_stream(frames, model, fdp, options).frames[5].has(mpeg4::FapId{23}));
}

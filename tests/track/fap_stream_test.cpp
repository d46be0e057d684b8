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
}

// The closed loop's readbacks and its verdict per FAP (pipeline/roundtrip.hpp), on the synthetic face model.
#include "afm/synthetic.hpp"
#include "pipeline/roundtrip.hpp"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>

namespace facedrive::pipeline
{
namespace
{

mpeg4::FapSequence played_stream(int n)
{
    mpeg4::FapSequence s;
    s.name = "test";
    for (int i = 0; i < n; ++i)
    {
        mpeg4::FapFrame f;
        f.frame_number = i;
        f.set(mpeg4::FapId{3}, 300 + 250 * std::sin(0.2 * i));
        f.set(mpeg4::FapId{31}, 200 * std::sin(0.13 * i + 0.5));
        f.set(mpeg4::FapId{64}, 100 * std::sin(0.3 * i)); // bend_nose: the synthetic head has no target
        s.frames.push_back(f);
    }
    return s;
}

// The synthetic head with the feature points of FAPs 3 and 31 where their targets move the skin most, the
// targets turned to move them the FAP's way.
afm::FaceModel model_with_feature_points()
{
    auto model = afm::make_synthetic_face_model();
    for (const int fap : {3, 31})
    {
        auto& target = model.targets[static_cast<std::size_t>(model.find_target(fap))];
        Eigen::Index peak = 0;
        target.position_deltas.colwise().norm().maxCoeff(&peak);
        const Eigen::Vector3f direction = mpeg4::fap_info(mpeg4::FapId{fap}).direction.cast<float>();
        if (target.position_deltas.col(peak).dot(direction) < 0)
        {
            target.position_deltas = -target.position_deltas;
        }
        model.fdp_positions[std::string(mpeg4::fap_info(mpeg4::FapId{fap}).feature_point)] =
            model.neutral.positions.col(peak);
    }
    return model;
}

TEST(Roundtrip, ATargetReadsBackAsItsOwnValue)
{
    const auto model = model_with_feature_points();
    const auto played = played_stream(80);
    const auto shown = fap_values_shown(model, played, ReadbackPlane::Volume, 31);
    ASSERT_EQ(shown.frames.size(), played.frames.size());
    const auto rows = mpeg4::compare_fap_sequences(played, shown);
    ASSERT_FALSE(rows.empty());
    const auto brow = std::find_if(rows.begin(), rows.end(), [](const auto& r) { return r.fap == 31; });
    ASSERT_NE(brow, rows.end());
    // The synthetic target is a bump, not calibrated: its point follows the value exactly, with some gain.
    EXPECT_GT(brow->r, 0.999);
    EXPECT_EQ(brow->lag, 0);
    EXPECT_GT(brow->gain, 0.01);
}

TEST(Roundtrip, SaysWhereEachFapIsLost)
{
    const auto model = model_with_feature_points();
    const auto played = played_stream(80);
    // The "camera" saw the jaw exactly, the brow not at all.
    mpeg4::FapSequence tracked = played;
    for (auto& f : tracked.frames)
    {
        f.set(mpeg4::FapId{31}, 0);
    }
    const auto result = analyse_roundtrip(model, played, tracked, {});
    ASSERT_EQ(result.rows.size(), 3u);
    EXPECT_EQ(result.rows[0].fap, 3);
    EXPECT_EQ(where_lost(result.rows[0]), "ok");
    EXPECT_EQ(result.rows[1].fap, 31);
    EXPECT_EQ(where_lost(result.rows[1]), "render/track/encode");
    EXPECT_EQ(result.rows[2].fap, 64);
    EXPECT_FALSE(result.rows[2].has_target);
    EXPECT_EQ(where_lost(result.rows[2]), "no target");
    const auto table = roundtrip_table({result});
    EXPECT_NE(table.find("| test | 31 | raise_l_i_eyebrow |"), std::string::npos) << table;
}

} // namespace
} // namespace facedrive::pipeline

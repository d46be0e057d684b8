// Decoupling of overlapping targets: each target moves its own feature point most and its neighbours' little,
// and the group moving together moves every feature point by the group's value, not several times over. The
// jaw's target holds the lips: a stream's lip values move the lips once (MPEG-4 open_jaw does not open them),
// and the lip and jaw targets fade out around the mouth corners, which their own FAPs move.
#include "anatomy/anatomy_config.hpp"
#include "anatomy/edited_config.hpp"
#include "anatomy/target_decoupling.hpp"
#include "core/error.hpp"

#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace facedrive::anatomy
{
namespace
{

// A row of vertices along x with three "lower lip" feature points (FAPs 10, 5, 11: raise_b_lip_lm,
// raise_b_midlip, raise_b_lip_rm, all up in MNS) and one far-away FAP 31 target outside the group.
struct Row
{
    Eigen::Matrix3Xf neutral;
    std::map<int, FeaturePoint> points;
    std::vector<afm::MorphTarget> targets;
    mpeg4::FapuSet fapu;
};

Row make_row()
{
    Row r;
    const int n = 81;
    r.neutral = Eigen::Matrix3Xf::Zero(3, n);
    for (int i = 0; i < n; ++i)
    {
        r.neutral(0, i) = -2.0f + 4.0f * static_cast<float>(i) / static_cast<float>(n - 1);
    }
    r.fapu.mns0 = 1024.0; // one model unit per MNS unit
    r.fapu.es0 = 1024.0;
    r.fapu.ens0 = 1024.0;
    r.fapu.mw0 = 1024.0;
    r.fapu.irisd0 = 1024.0;
    const std::map<int, int> vertex_of_fap = {{10, 30}, {5, 40}, {11, 50}, {31, 5}};
    for (const auto& [fap, v] : vertex_of_fap)
    {
        r.points[fap] = FeaturePoint{r.neutral.col(v), v};
        afm::MorphTarget t;
        t.fap = fap;
        t.reference_value = 256;
        t.position_deltas = Eigen::Matrix3Xf::Zero(3, n);
        // Every group target lifts the whole row, peaking at its own feature point.
        for (int i = 0; i < n; ++i)
        {
            const float x = r.neutral(0, i) - r.neutral(0, v);
            t.position_deltas(1, i) = 256.0f * std::exp(-x * x / 2.0f);
        }
        r.targets.push_back(std::move(t));
    }
    return r;
}

float own_value(const Row& r, const afm::MorphTarget& t)
{
    return t.position_deltas(1, r.points.at(t.fap).vertex);
}

TEST(AnatomyDecoupling, EachTargetMovesItsOwnFeaturePointMostAndItsNeighboursLittle)
{
    Row r = make_row();
    const Row before = r;
    const auto reports = decouple_targets(r.targets, {{5, 10, 11}}, r.neutral, r.points, r.fapu);
    ASSERT_EQ(reports.size(), 1u);
    EXPECT_GT(reports[0].largest_cross, 0.8);
    EXPECT_LT(reports[0].largest_after, 0.5);
    for (std::size_t k = 0; k < 3; ++k)
    {
        const auto& t = r.targets[k];
        // Alone a FAP moves its point by about half its value on this row (0.49-0.6): the shares are scaled
        // for the group moving together, as real streams move it.
        EXPECT_GT(own_value(r, t), 0.4f * 256.0f) << "FAP " << t.fap;
        for (std::size_t j = 0; j < 3; ++j)
        {
            if (j != k)
            {
                EXPECT_LT(t.position_deltas(1, r.points.at(r.targets[j].fap).vertex), own_value(r, t))
                    << "FAP " << t.fap << " at FAP " << r.targets[j].fap << "'s point";
            }
        }
    }
    // FAP 31 is in no group: untouched.
    EXPECT_EQ(r.targets[3].position_deltas, before.targets[3].position_deltas);
}

TEST(AnatomyDecoupling, TheGroupMovingTogetherMovesLikeOneTargetNotThree)
{
    Row r = make_row();
    const Row before = r;
    decouple_targets(r.targets, {{5, 10, 11}}, r.neutral, r.points, r.fapu);
    Eigen::Matrix3Xf together = Eigen::Matrix3Xf::Zero(3, r.neutral.cols());
    Eigen::Matrix3Xf naive = together;
    for (int k = 0; k < 3; ++k)
    {
        together += r.targets[static_cast<std::size_t>(k)].position_deltas;
        naive += before.targets[static_cast<std::size_t>(k)].position_deltas;
    }
    for (const int fap : {5, 10, 11})
    {
        const auto v = r.points.at(fap).vertex;
        EXPECT_GT(naive(1, v), 2.0f * 256.0f); // the overlap counted over and over
        // The shares are scaled so that the whole group at one value moves every feature point by it.
        EXPECT_NEAR(together(1, v), 256.0f, 1e-2f) << "FAP " << fap;
    }
}

TEST(AnatomyDecoupling, LeavesADirectionWithOneTargetAlone)
{
    Row r = make_row();
    r.targets[1].reference_value = -256; // FAP 5 now the only negative one
    r.targets[1].position_deltas *= -1.0f;
    const Row before = r;
    const auto reports = decouple_targets(r.targets, {{5, 10, 11}}, r.neutral, r.points, r.fapu);
    ASSERT_EQ(reports.size(), 1u);
    EXPECT_FALSE(reports[0].negative);
    EXPECT_EQ(r.targets[1].position_deltas, before.targets[1].position_deltas);
}

// The row above with an open_jaw target (FAP 3, down in MNS at the chin, vertex 75) that carries the lower
// lip too: the row's right half drops rigidly, the left half (the lip's three points among it) by a part.
afm::MorphTarget jaw_target(const Row& r)
{
    afm::MorphTarget jaw;
    jaw.fap = 3;
    jaw.reference_value = 512;
    jaw.position_deltas = Eigen::Matrix3Xf::Zero(3, r.neutral.cols());
    for (Eigen::Index i = 0; i < r.neutral.cols(); ++i)
    {
        jaw.position_deltas(1, i) = -300.0f * (0.5f + 0.25f * r.neutral(0, i));
    }
    return jaw;
}

TEST(AnatomyJawHoldsLips, TheLipFeaturePointsStayAtTheNeutralAndTheChinStillDrops)
{
    Row r = make_row();
    decouple_targets(r.targets, {{5, 10, 11}}, r.neutral, r.points, r.fapu);
    r.targets.push_back(jaw_target(r));
    const afm::MorphTarget carried = r.targets.back();
    const auto reports = hold_feature_points(r.targets, {3}, {5, 10, 11, 12}, r.points, r.fapu);
    ASSERT_EQ(reports.size(), 1u);
    EXPECT_EQ(reports[0].held_faps, (std::vector<int>{5, 10, 11})); // 12 has no target here
    EXPECT_GT(reports[0].largest_before, 0.2);
    EXPECT_LT(reports[0].largest_after, 1e-3);
    const auto& jaw = r.targets.back();
    for (const int fap : {5, 10, 11})
    {
        const auto v = r.points.at(fap).vertex;
        EXPECT_LT(carried.position_deltas(1, v), -50.0f) << "FAP " << fap;
        EXPECT_NEAR(jaw.position_deltas(1, v), 0.0f, 0.5f) << "FAP " << fap;
    }
    // Away from the lips (the chin end of the row, 1.5 lip spacings past the last point, where the lip
    // targets still reach: -256 of -300 here) most of the jaw's own drop is kept.
    EXPECT_LT(jaw.position_deltas(1, 80), 0.75f * carried.position_deltas(1, 80));
    // The lip targets themselves are untouched.
    Row plain = make_row();
    decouple_targets(plain.targets, {{5, 10, 11}}, plain.neutral, plain.points, plain.fapu);
    for (std::size_t k = 0; k < 3; ++k)
    {
        EXPECT_EQ(r.targets[k].position_deltas, plain.targets[k].position_deltas);
    }
}

TEST(AnatomyJawHoldsLips, AStreamsLipValueMovesTheLipOnceWithTheJawOpen)
{
    Row r = make_row();
    decouple_targets(r.targets, {{5, 10, 11}}, r.neutral, r.points, r.fapu);
    r.targets.push_back(jaw_target(r));
    hold_feature_points(r.targets, {3}, {5, 10, 11}, r.points, r.fapu);
    // A frame as a real stream sends it: jaw open at 512 and the whole lower lip down by 300 (weight -300 /
    // 256 of the upward lip targets): the lip points read -300, the encoder's absolute value.
    Eigen::Matrix3Xf frame = r.targets.back().position_deltas;
    for (std::size_t k = 0; k < 3; ++k)
    {
        frame += (-300.0f / 256.0f) * r.targets[k].position_deltas;
    }
    for (const int fap : {5, 10, 11})
    {
        EXPECT_NEAR(frame(1, r.points.at(fap).vertex), -300.0f, 1.0f) << "FAP " << fap;
    }
}

TEST(AnatomyJawHoldsLips, WithoutJawTargetsNothingChanges)
{
    Row r = make_row();
    const Row before = r;
    EXPECT_TRUE(hold_feature_points(r.targets, {3}, {5, 10, 11}, r.points, r.fapu).empty());
    for (std::size_t k = 0; k < r.targets.size(); ++k)
    {
        EXPECT_EQ(r.targets[k].position_deltas, before.targets[k].position_deltas);
    }
}

TEST(AnatomyJawHoldsLips, TheShippedRulesHoldTheUpperLipFromTheLowerAndBothLipsFromTheJaw)
{
    const auto config = load_anatomy_config();
    ASSERT_EQ(config.held_points.size(), 2u);
    const std::vector<int> corners{6, 7, 12, 13, 53, 54, 59, 60};
    EXPECT_EQ(config.held_points[0].moved_by, (std::vector<int>{5, 10, 11, 52, 57, 58}));
    EXPECT_EQ(config.held_points[1].moved_by, std::vector<int>{3}); // last: over the final lip targets
    EXPECT_EQ(config.held_points[1].hold.size(), 12u);
    for (const auto& rule : config.held_points)
    {
        // The lower lip and the jaw leave the corners to their own FAPs.
        EXPECT_EQ(rule.hold_smoothly, corners);
        EXPECT_GT(rule.smooth_radius_mw0, 0.0);
    }
}

// The row with the jaw target and a "corner" (FAP 12, vertex 20) held smoothly by the jaw (kept at its own
// point, the chin, FAP 3 at vertex 75), with a support of 1 row unit (20 vertices).
struct SmoothHold
{
    Row row;
    afm::MorphTarget carried;
};

SmoothHold smooth_hold()
{
    SmoothHold h{make_row(), {}};
    Row& r = h.row;
    r.points[12] = FeaturePoint{r.neutral.col(20), 20};
    r.points[3] = FeaturePoint{r.neutral.col(75), 75};
    r.targets.push_back(jaw_target(r));
    h.carried = r.targets.back();
    return h;
}

TEST(AnatomyJawHoldsCorners, TheCornerStaysTheChinDropsAndNothingMovesAgainstTheJaw)
{
    SmoothHold h = smooth_hold();
    Row& r = h.row;
    const auto reports =
        hold_feature_points_smoothly(r.targets, {3}, {12}, r.neutral, 1.0f, r.points, r.fapu);
    ASSERT_EQ(reports.size(), 1u);
    EXPECT_EQ(reports[0].held_faps, std::vector<int>{12});
    EXPECT_GT(reports[0].largest_before, 0.1); // -75 at the corner for 512 at the chin
    EXPECT_LT(reports[0].largest_after, 1e-6);
    const auto& jaw = r.targets.back();
    EXPECT_NEAR(jaw.position_deltas(1, 20), 0.0f, 1e-3f);                          // held
    EXPECT_FLOAT_EQ(jaw.position_deltas(1, 75), h.carried.position_deltas(1, 75)); // kept
    for (Eigen::Index v = 0; v < r.neutral.cols(); ++v)
    {
        // A fade of the jaw's own motion: each vertex keeps a share in [0, 1] of it, never the opposite.
        const float before = h.carried.position_deltas(1, v), after = jaw.position_deltas(1, v);
        EXPECT_LE(std::abs(after), std::abs(before) + 1e-4f) << v;
        EXPECT_GE(after * before, 0.0f) << v;
        if (std::abs(v - 20) >= 20)
        {
            EXPECT_EQ(after, before) << v; // beyond the support
        }
    }
    // Smooth: the fade adds at most the carried motion times the Wendland function's steepest slope (2.11
    // per support) to the step between neighbours (0.05 row units apart): a fade with a seam would add the
    // whole motion in one step.
    float step_before = 0, step_after = 0, largest = 0;
    for (Eigen::Index v = 1; v < r.neutral.cols(); ++v)
    {
        step_before = std::max(
            step_before, std::abs(h.carried.position_deltas(1, v) - h.carried.position_deltas(1, v - 1)));
        step_after =
            std::max(step_after, std::abs(jaw.position_deltas(1, v) - jaw.position_deltas(1, v - 1)));
        largest = std::max(largest, v < 40 ? std::abs(h.carried.position_deltas(1, v)) : 0.0f);
    }
    EXPECT_GT(step_after, step_before);
    EXPECT_LT(step_after, step_before + 2.11f * 0.05f * largest);
    // Other targets are untouched.
    Row plain = make_row();
    for (std::size_t k = 0; k < plain.targets.size(); ++k)
    {
        EXPECT_EQ(r.targets[k].position_deltas, plain.targets[k].position_deltas);
    }
}

TEST(AnatomyJawHoldsCorners, AHeldPointInsideTheSupportOfTheKeptOneStillHoldsBoth)
{
    SmoothHold h = smooth_hold();
    Row& r = h.row;
    r.points[12] = FeaturePoint{r.neutral.col(65), 65}; // half the support from the chin
    hold_feature_points_smoothly(r.targets, {3}, {12}, r.neutral, 1.0f, r.points, r.fapu);
    const auto& jaw = r.targets.back();
    EXPECT_NEAR(jaw.position_deltas(1, 65), 0.0f, 1e-2f);
    EXPECT_NEAR(jaw.position_deltas(1, 75), h.carried.position_deltas(1, 75), 1e-2f);
}

TEST(AnatomyJawHoldsCorners, NoHeldPointWithAFeaturePointChangesNothing)
{
    SmoothHold h = smooth_hold();
    Row& r = h.row;
    EXPECT_TRUE(
        hold_feature_points_smoothly(r.targets, {3}, {13}, r.neutral, 1.0f, r.points, r.fapu).empty());
    EXPECT_EQ(r.targets.back().position_deltas, h.carried.position_deltas);
}

TEST(AnatomyJawHoldsLips, ARuleNamingARotationFapIsRefusedWithTheFile)
{
    const std::string error = config_error_after_editing_targets(
        "facedrive_held_points_test", [](nlohmann::json& targets)
        { targets["held_points"] = nlohmann::json::parse(R"([{"moved_by": [3], "hold": [5, 48]}])"); });
    ASSERT_FALSE(error.empty()) << "FAP 48 accepted";
    EXPECT_NE(error.find("fap_targets.json"), std::string::npos) << error;
    EXPECT_NE(error.find("48"), std::string::npos) << error;
}

TEST(AnatomyJawHoldsLips, ASmoothHoldWithoutARadiusIsRefusedWithTheFile)
{
    const std::string error = config_error_after_editing_targets(
        "facedrive_held_points_radius_test", [](nlohmann::json& targets)
        { targets["held_points"] = nlohmann::json::parse(R"([{"moved_by": [3], "hold_smoothly": [12]}])"); });
    ASSERT_FALSE(error.empty()) << "hold_smoothly without smooth_radius_mw0 accepted";
    EXPECT_NE(error.find("fap_targets.json"), std::string::npos) << error;
    EXPECT_NE(error.find("smooth_radius_mw0"), std::string::npos) << error;
}

} // namespace
} // namespace facedrive::anatomy

// The ARKit-52 name table, the retargeting data (data/interop/arkit_faps.json) and its two directions,
// and the per-take calibration with its file round trip.
#include "core/assets.hpp"
#include "core/error.hpp"
#include "interop/arkit.hpp"
#include "interop/arkit_retarget.hpp"
#include "interop/take_calibration.hpp"

#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <random>
#include <set>

namespace facedrive::interop
{
namespace
{

int shape(const char* name)
{
    const auto k = find_arkit_shape(name);
    EXPECT_TRUE(k.has_value()) << name;
    return k.value_or(0);
}

TEST(ArkitNames, FiftyTwoUniqueNamesInTheThreeSpellings)
{
    std::set<std::string_view> names(arkit_shape_names().begin(), arkit_shape_names().end());
    EXPECT_EQ(names.size(), 52u);
    for (int k = 0; k < arkit_shape_count; ++k)
    {
        const std::string apple(arkit_shape_names()[static_cast<std::size_t>(k)]);
        EXPECT_EQ(find_arkit_shape(apple), k);
        EXPECT_EQ(find_arkit_shape(live_link_name(apple)), k);
    }
    EXPECT_EQ(find_arkit_shape("eyeBlink_L"), shape("eyeBlinkLeft"));
    EXPECT_EQ(find_arkit_shape("MOUTHUPPERUP_R"), shape("mouthUpperUpRight"));
    EXPECT_EQ(find_arkit_shape("browinnerup"), shape("browInnerUp"));
    EXPECT_FALSE(find_arkit_shape("eyeBlink").has_value());
    EXPECT_FALSE(find_arkit_shape("HeadYaw").has_value());
    EXPECT_EQ(find_pose_channel("headyaw"), PoseChannel::HeadYaw);
    EXPECT_EQ(find_pose_channel("RightEyeRoll"), PoseChannel::RightEyeRoll);
}

class Retarget : public ::testing::Test
{
protected:
    static void SetUpTestSuite()
    {
        retarget_ = std::make_unique<ArkitRetarget>(ArkitRetarget::load_default());
    }
    static inline std::unique_ptr<ArkitRetarget> retarget_;
    const ArkitRetarget& r() const { return *retarget_; }
};

TEST_F(Retarget, DataFileLoadsWithEveryShapeDrivingSomething)
{
    for (int k = 0; k < arkit_shape_count; ++k)
    {
        EXPECT_GT(r().matrix().row(k).cwiseAbs().maxCoeff(), 0.0) << arkit_shape_names()[k];
    }
    EXPECT_EQ(r().vrm_presets().size(), 12u);
    EXPECT_EQ(r().angles().size(), 7u);
}

TEST_F(Retarget, ShapesFollowTheFapDirections)
{
    auto faps_of = [&](const char* name)
    {
        ArkitFrame f;
        f.weights[static_cast<std::size_t>(shape(name))] = 1.0f;
        mpeg4::FapFrame out;
        r().to_faps(f, out);
        return out;
    };
    EXPECT_GT(faps_of("jawOpen").value({3}), 500);        // open_jaw is downward
    EXPECT_GT(faps_of("eyeBlinkLeft").value({19}), 500);  // close_t_l_eyelid
    EXPECT_EQ(faps_of("eyeBlinkLeft").value({20}), 0);    // not the right eye
    EXPECT_GT(faps_of("mouthSmileRight").value({13}), 0); // raise_r_cornerlip
    EXPECT_GT(faps_of("browInnerUp").value({31}), 0);     // raise_l_i_eyebrow
    EXPECT_LT(faps_of("browDownLeft").value({33}), 0);
    EXPECT_LT(faps_of("jawLeft").value({15}), 0);        // shift_jaw is positive to the right
    EXPECT_GT(faps_of("eyeLookOutLeft").value({23}), 0); // toward the face's left
    EXPECT_LT(faps_of("eyeLookOutRight").value({24}), 0);
    EXPECT_FALSE(faps_of("jawOpen").has({49})); // no head pose without angles
}

TEST_F(Retarget, AnglesMapOntoRotationFapsBothWays)
{
    ArkitFrame f;
    f.has_head_pose = f.has_eye_pose = true;
    f.pose[static_cast<std::size_t>(PoseChannel::HeadPitch)] = 0.2f;
    f.pose[static_cast<std::size_t>(PoseChannel::HeadYaw)] = -0.1f;
    f.pose[static_cast<std::size_t>(PoseChannel::LeftEyeYaw)] = 0.3f;
    f.weights[static_cast<std::size_t>(shape("eyeLookOutLeft"))] = 1.0f; // overridden by the angle
    mpeg4::FapFrame faps;
    r().to_faps(f, faps);
    EXPECT_EQ(faps.value({48}), 20000);  // pitch down
    EXPECT_EQ(faps.value({49}), 10000);  // Live Link yaw < 0 is toward the subject's left: MPEG-4 yaw > 0
    EXPECT_EQ(faps.value({23}), -30000); // the left eye's angle wins over eyeLookOutLeft
    ArkitFrame back;
    r().angles_from_faps(faps, back);
    EXPECT_TRUE(back.has_head_pose && back.has_eye_pose);
    EXPECT_FLOAT_EQ(back.angle(PoseChannel::HeadPitch), 0.2f);
    EXPECT_FLOAT_EQ(back.angle(PoseChannel::HeadYaw), -0.1f);
    EXPECT_FLOAT_EQ(back.angle(PoseChannel::LeftEyeYaw), 0.3f);
}

TEST_F(Retarget, SolverRecoversSparseWeightsOfDistinctShapes)
{
    // Shapes whose FAP vectors are not (nearly) combinations of other shapes'. Not so: the lip corner
    // shapes (dimple, mouthLeft/Right, stretch, pucker, funnel, rolls), which share a few lip FAPs.
    const char* names[] = {"jawOpen",     "eyeBlinkLeft",      "eyeBlinkRight",   "mouthSmileLeft",
                           "browInnerUp", "browOuterUpRight",  "cheekPuff",       "noseSneerLeft",
                           "jawForward",  "mouthUpperUpRight", "mouthShrugLower", "tongueOut"};
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    ArkitSolver solver(r());
    for (int trial = 0; trial < 20; ++trial)
    {
        ArkitFrame truth;
        for (const char* n : names)
        {
            truth.weights[static_cast<std::size_t>(shape(n))] = u(rng) < 0.5f ? u(rng) : 0.0f;
        }
        mpeg4::FapFrame faps;
        r().to_faps(truth, faps, false);
        const ArkitFrame got = solver.solve(faps);
        for (int k = 0; k < arkit_shape_count; ++k)
        {
            EXPECT_NEAR(got.weights[static_cast<std::size_t>(k)], truth.weights[static_cast<std::size_t>(k)],
                        0.01)
                << arkit_shape_names()[k] << " trial " << trial;
        }
    }
}

TEST_F(Retarget, SolverIgnoresFapsTheFrameDoesNotSend)
{
    mpeg4::FapFrame faps; // only open_jaw is sent: the other shapes stay at 0 whatever the other values are
    faps.set({3}, 512);
    faps.values[18] = 900; // FAP 19 value without its mask bit
    ArkitSolver solver(r());
    const ArkitFrame got = solver.solve(faps);
    EXPECT_NEAR(got.weights[static_cast<std::size_t>(shape("jawOpen"))], 0.5, 0.01);
    EXPECT_EQ(got.weights[static_cast<std::size_t>(shape("eyeBlinkLeft"))], 0.0f);
    EXPECT_FALSE(got.has_head_pose);
}

TEST_F(Retarget, ArkitCalibrationRemovesRestAndStretchesTheRange)
{
    std::vector<ArkitFrame> take(200);
    const int smile = shape("mouthSmileLeft");
    for (std::size_t i = 0; i < take.size(); ++i)
    {
        take[i].weights[static_cast<std::size_t>(smile)] = 0.1f + 0.7f * static_cast<float>(i) / 199.0f;
    }
    const TakeCalibration c = calibrate_arkit_take(take, r().calibration());
    ArkitFrame rest = take.front(), top = take.back();
    apply_calibration(c, rest);
    apply_calibration(c, top);
    EXPECT_NEAR(rest.weights[static_cast<std::size_t>(smile)], 0.0, 0.01);
    EXPECT_NEAR(top.weights[static_cast<std::size_t>(smile)], 1.0, 0.01);
    // A shape that barely moves is not stretched to noise (min_extent).
    EXPECT_LE(c.channels[static_cast<std::size_t>(shape("jawOpen"))].positive_gain, 1.0 / 0.5 + 1e-9);
}

TEST_F(Retarget, FapCalibrationMapsThePersonsRangeOntoTheTables)
{
    mpeg4::FapSequence sequence;
    for (int i = 0; i <= 100; ++i)
    {
        mpeg4::FapFrame f;
        f.set({3}, 4.0 * i); // this person's jaw opens to 400
        sequence.frames.push_back(f);
    }
    const TakeCalibration c = calibrate_fap_take(sequence, r());
    mpeg4::FapFrame wide = sequence.frames.back();
    apply_calibration(c, wide);
    EXPECT_NEAR(wide.value({3}), 1024.0 * 400.0 / 396.0, 5.0); // 99th percentile 396 -> jawOpen's 1024
}

TEST_F(Retarget, CalibrationFileRoundTripAndBadFiles)
{
    const auto dir = std::filesystem::temp_directory_path() / "facedrive_interop_calibration";
    std::filesystem::create_directories(dir);
    TakeCalibration c = identity_calibration(CalibrationKind::Fap);
    c.channels[2] = {1.5, 2.0, 0.5};
    c.source = "test";
    save_calibration(dir / "c.json", c);
    const TakeCalibration back = load_calibration(dir / "c.json");
    EXPECT_EQ(back.kind, CalibrationKind::Fap);
    EXPECT_EQ(back.channels[2].rest, 1.5);
    EXPECT_EQ(back.channels[2].positive_gain, 2.0);
    EXPECT_EQ(back.channels[2].negative_gain, 0.5);
    std::ofstream(dir / "bad.json")
        << R"({"format": "facedrive-arkit-calibration", "version": 1, "kind": "arkit",
        "channels": [{"name": "notAShape", "rest": 0, "positive_gain": 1, "negative_gain": 1}]})";
    try
    {
        (void)load_calibration(dir / "bad.json");
        FAIL() << "expected an Error";
    }
    catch (const Error& e)
    {
        EXPECT_NE(std::string(e.what()).find("bad.json: channel 'notAShape'"), std::string::npos) << e.what();
    }
    std::filesystem::remove_all(dir);
}

} // namespace
} // namespace facedrive::interop

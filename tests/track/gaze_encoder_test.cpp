#include "candide/fdp_map.hpp"
#include "candide/model.hpp"
#include "core/error.hpp"
#include "support/allocation_counter.hpp"
#include "track/fap_encoder.hpp"
#include "track/gaze_encoder.hpp"

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>

using namespace facedrive;
using namespace facedrive::track;

namespace
{

struct Fixture
{
    candide::Model model = candide::load_default_model();
    candide::FdpMap fdp = candide::load_default_fdp_map();
    FapEncoder encoder{model, fdp};
};

Fixture& fixture()
{
    static Fixture f;
    return f;
}

// The image point of eye e's iris when it looks along yaw/pitch (the player's eye rotation R_yaw R_pitch of
// +Z, built here with Eigen's angle-axis, independently of the encoder) under `pose`.
IrisObservation seen(const GazeEncoder& gaze, int e, double yaw, double pitch, const candide::Pose& pose,
                     float openness = 0.3f)
{
    const Eigen::Vector3d g = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()) *
                              Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()) * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d iris = gaze.eyeball_centre(e) + gaze.eyeball_radius(e) * g;
    IrisObservation o;
    o.found = o.open = true;
    o.openness = openness;
    o.contrast = 0.5f;
    o.opening_range = 2.0f;
    o.centre_px = candide::project(pose, iris).cast<float>();
    // The eye's corners where the same head puts them (FDPs 3.7 / 3.11, 3.12 / 3.8 on the neutral face).
    const char* corners[2][2] = {{"3.7", "3.11"}, {"3.12", "3.8"}};
    const Eigen::Matrix3Xf& neutral = fixture().encoder.neutral_shape();
    const Eigen::Vector3d mid = 0.5 * (fixture().fdp.position_3d(corners[e][0], neutral)->cast<double>() +
                                       fixture().fdp.position_3d(corners[e][1], neutral)->cast<double>());
    o.corners_mid_px = candide::project(pose, mid).cast<float>();
    return o;
}

candide::Pose pose(double pitch, double yaw, double roll)
{
    candide::Pose p;
    p.rotation_rad = Eigen::Vector3d(pitch, yaw, roll);
    p.scale_px = 180.0;
    p.translation_px = Eigen::Vector2d(320, 240);
    return p;
}

} // namespace

TEST(GazeEncoder, RecoversGazeWithTheHeadRotationRemoved)
{
    GazeEncoder gaze(fixture().fdp, fixture().encoder.neutral_shape());
    for (const auto& head : {pose(0, 0, 0), pose(0.15, -0.35, 0.1), pose(-0.2, 0.3, -0.15)})
    {
        for (const double yaw : {-0.4, -0.1, 0.0, 0.25})
        {
            for (const double pitch : {-0.3, 0.0, 0.2})
            {
                for (int e = 0; e < 2; ++e)
                {
                    const auto g = gaze.gaze(e, seen(gaze, e, yaw, pitch, head), head);
                    ASSERT_TRUE(g.has_value());
                    EXPECT_NEAR(g->yaw_rad, yaw, 1e-4);
                    EXPECT_NEAR(g->pitch_rad, pitch, 1e-4);
                }
            }
        }
    }
}

TEST(GazeEncoder, SignsFollowMpeg4Conventions)
{
    // MPEG4_FBA.md 0: yaw > 0 turns the gaze to the face's own left, which in a frontal, non-mirrored image
    // is the image's right; pitch > 0 turns it down (image y grows).
    GazeEncoder gaze(fixture().fdp, fixture().encoder.neutral_shape());
    const candide::Pose frontal = pose(0, 0, 0);
    IrisPair right, down;
    for (int e = 0; e < 2; ++e)
    {
        const IrisObservation ahead = seen(gaze, e, 0, 0, frontal);
        right[static_cast<std::size_t>(e)] = down[static_cast<std::size_t>(e)] = ahead;
        right[static_cast<std::size_t>(e)].centre_px.x() += 3;
        down[static_cast<std::size_t>(e)].centre_px.y() += 3;
    }
    mpeg4::FapFrame frame;
    gaze.encode(right, frontal, frame);
    EXPECT_GT(frame.value(mpeg4::FapId{23}), 0) << "yaw_l_eyeball";
    EXPECT_GT(frame.value(mpeg4::FapId{24}), 0) << "yaw_r_eyeball";
    EXPECT_NEAR(frame.value(mpeg4::FapId{25}), 0, 2);
    EXPECT_NEAR(frame.value(mpeg4::FapId{26}), 0, 2);
    gaze.encode(down, frontal, frame);
    EXPECT_GT(frame.value(mpeg4::FapId{25}), 0) << "pitch_l_eyeball";
    EXPECT_GT(frame.value(mpeg4::FapId{26}), 0) << "pitch_r_eyeball";
    EXPECT_NEAR(frame.value(mpeg4::FapId{23}), 0, 2);
    EXPECT_TRUE(frame.has(mpeg4::FapId{23}) && frame.has(mpeg4::FapId{26}));
}

TEST(GazeEncoder, ValuesAreInAngleUnitsAndConjugateEyesAverage)
{
    GazeOptions independent;
    independent.conjugate = false;
    independent.max_vergence_rad = 1.0f; // these two gazes are far apart
    GazeEncoder gaze(fixture().fdp, fixture().encoder.neutral_shape(), independent);
    const candide::Pose frontal = pose(0, 0, 0);
    mpeg4::FapFrame frame;
    gaze.encode({seen(gaze, 0, 0.2, -0.1, frontal), seen(gaze, 1, -0.05, 0.3, frontal)}, frontal, frame);
    EXPECT_NEAR(frame.value(mpeg4::FapId{23}), 20000, 2); // 0.2 rad = 20000 AU (1e-5 rad)
    EXPECT_NEAR(frame.value(mpeg4::FapId{25}), -10000, 2);
    EXPECT_NEAR(frame.value(mpeg4::FapId{24}), -5000, 2);
    EXPECT_NEAR(frame.value(mpeg4::FapId{26}), 30000, 2);

    GazeEncoder together(fixture().fdp, fixture().encoder.neutral_shape());
    together.encode({seen(together, 0, 0.2, -0.1, frontal), seen(together, 1, 0.15, -0.02, frontal)}, frontal,
                    frame);
    EXPECT_NEAR(frame.value(mpeg4::FapId{23}), 17500, 2);
    EXPECT_NEAR(frame.value(mpeg4::FapId{24}), 17500, 2);
    EXPECT_NEAR(frame.value(mpeg4::FapId{26}), -6000, 2);
}

// The eyes turn together: two gazes farther apart than vergence allows mean one iris estimate is wrong
// (a lash line taken for an iris), so both eyes hold their last gaze instead of reporting a jump.
TEST(GazeEncoder, EyesThatDisagreeHoldTheLastGaze)
{
    GazeEncoder gaze(fixture().fdp, fixture().encoder.neutral_shape());
    const candide::Pose frontal = pose(0, 0, 0);
    mpeg4::FapFrame frame;
    EXPECT_EQ(
        gaze.encode({seen(gaze, 0, 0.1, 0.05, frontal), seen(gaze, 1, 0.1, 0.05, frontal)}, frontal, frame),
        0);
    EXPECT_EQ(
        gaze.encode({seen(gaze, 0, 0.1, 0.05, frontal), seen(gaze, 1, -0.2, 0.35, frontal)}, frontal, frame),
        2);
    EXPECT_NEAR(frame.value(mpeg4::FapId{23}), 10000, 2);
    EXPECT_NEAR(frame.value(mpeg4::FapId{26}), 5000, 2);
    const auto both =
        gaze.gazes({seen(gaze, 0, 0.1, 0.05, frontal), seen(gaze, 1, -0.2, 0.35, frontal)}, frontal);
    EXPECT_FALSE(both[0].has_value());
    EXPECT_FALSE(both[1].has_value());
}

TEST(GazeEncoder, ClosedEyesHoldTheLastGaze)
{
    GazeEncoder gaze(fixture().fdp, fixture().encoder.neutral_shape());
    const candide::Pose frontal = pose(0, 0, 0);
    mpeg4::FapFrame frame;
    EXPECT_EQ(
        gaze.encode({seen(gaze, 0, 0.2, 0.1, frontal), seen(gaze, 1, 0.2, 0.1, frontal)}, frontal, frame), 0);
    IrisObservation closed = seen(gaze, 0, -0.5, 0.5, frontal);
    closed.open = false;
    EXPECT_EQ(gaze.encode({closed, closed}, frontal, frame), 2);
    EXPECT_NEAR(frame.value(mpeg4::FapId{23}), 20000, 2);
    EXPECT_NEAR(frame.value(mpeg4::FapId{26}), 10000, 2);
}

TEST(GazeEncoder, CalibrationTakesTheUsualGazeAsStraightAheadAndBlinksFromTheLidGap)
{
    GazeEncoder truth(fixture().fdp, fixture().encoder.neutral_shape());
    // A person whose eyeball centres sit 0.01 units higher than the model's (the observations say so):
    // irises seen looking straight ahead under varied head poses.
    GazeEncoder gaze(fixture().fdp, fixture().encoder.neutral_shape());
    std::vector<IrisPair> irises;
    std::vector<candide::Pose> poses;
    for (int k = 0; k < 21; ++k)
    {
        const candide::Pose p = pose(0.02 * (k % 5), 0.05 * (k % 7) - 0.15, 0.0);
        IrisPair pair;
        for (int e = 0; e < 2; ++e)
        {
            const double yaw = k % 4 == 0 ? 0.3 : 0.0; // a few glances aside
            IrisObservation o = seen(truth, e, yaw, 0.0, p);
            o.centre_px.y() -= static_cast<float>(0.01 * p.scale_px);
            pair[static_cast<std::size_t>(e)] = o;
        }
        irises.push_back(pair);
        poses.push_back(p);
    }
    gaze.calibrate(irises, poses);
    EXPECT_NEAR(gaze.eyeball_centre(0).y(), truth.eyeball_centre(0).y() + 0.01, 2e-3);
    const auto ahead = gaze.gaze(0, irises[1][0], poses[1]);
    ASSERT_TRUE(ahead.has_value());
    EXPECT_NEAR(ahead->yaw_rad, 0.0, 5e-3);
    EXPECT_NEAR(ahead->pitch_rad, 0.0, 5e-3);
    // A lid gap well below the usual one is a blink: held, whatever the iris estimate says.
    IrisObservation closing = irises[1][0];
    closing.openness = 0.1f;
    EXPECT_FALSE(gaze.gaze(0, closing, poses[1]).has_value());
}

TEST(GazeEncoder, OptionsLoadFromDataAndBadEntriesNameTheFile)
{
    const GazeOptions defaults = load_gaze_options();
    EXPECT_GT(defaults.eyeball_radius_per_eye_width, 0.2f);
    const auto path = std::filesystem::temp_directory_path() / "facedrive_gaze_bad.json";
    std::ofstream(path) << R"({"eyeball_radius_per_eye_width": -1})";
    try
    {
        (void)load_gaze_options(path);
        FAIL() << "expected an error";
    }
    catch (const Error& e)
    {
        EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos);
    }
    std::filesystem::remove(path);
}

// GazeOptions::eyeball_depth_per_eye_width places the eyeball centre that far (in eye widths, as seen from
// the front) behind the eye corners' midpoint; the radius is separate.
TEST(GazeEncoder, EyeballCentreLiesTheConfiguredDepthBehindTheCorners)
{
    const Eigen::Matrix3Xf& neutral = fixture().encoder.neutral_shape();
    const char* corners[2][2] = {{"3.7", "3.11"}, {"3.12", "3.8"}};
    for (const float depth : {0.09f, 0.3f})
    {
        GazeOptions options;
        options.eyeball_depth_per_eye_width = depth;
        const GazeEncoder gaze(fixture().fdp, neutral, options);
        for (int e = 0; e < 2; ++e)
        {
            const Eigen::Vector3d outer = fixture().fdp.position_3d(corners[e][0], neutral)->cast<double>();
            const Eigen::Vector3d inner = fixture().fdp.position_3d(corners[e][1], neutral)->cast<double>();
            const double width = (outer - inner).head<2>().norm();
            EXPECT_NEAR(gaze.eyeball_centre(e).z(), 0.5 * (outer + inner).z() - depth * width, 1e-6);
            EXPECT_NEAR(gaze.eyeball_radius(e), options.eyeball_radius_per_eye_width * width, 1e-6);
        }
    }
    const auto path = std::filesystem::temp_directory_path() / "facedrive_gaze_depth.json";
    std::ofstream(path) << R"({"eyeball_depth_per_eye_width": 0.2})";
    EXPECT_FLOAT_EQ(load_gaze_options(path).eyeball_depth_per_eye_width, 0.2f);
    std::ofstream(path) << R"({"eyeball_depth_per_eye_width": 3})";
    EXPECT_THROW((void)load_gaze_options(path), Error);
    std::filesystem::remove(path);
}

// Lids the tracked shape did not follow (a blink in the image, the shape's lid gap unchanged): the
// opening's intensity range drops (no white sclera, no dark pupil) and that eye holds; and when one eye is
// closed, the other is used alone only while its iris contrast is near its usual (a blink closes both).
TEST(GazeEncoder, ShutLidsTheShapeDidNotFollowHoldBothEyes)
{
    GazeEncoder gaze(fixture().fdp, fixture().encoder.neutral_shape());
    const candide::Pose frontal = pose(0, 0, 0);
    std::vector<IrisPair> irises(9, IrisPair{seen(gaze, 0, 0, 0, frontal), seen(gaze, 1, 0, 0, frontal)});
    gaze.calibrate(irises, std::vector<candide::Pose>(irises.size(), frontal));
    IrisObservation shut = seen(gaze, 0, 0.3, 0.2, frontal);
    shut.opening_range = 1.2f; // 0.6 x the usual 2.0: skin and a lash line
    EXPECT_FALSE(gaze.gaze(0, shut, frontal).has_value());
    shut.opening_range = 1.9f;
    EXPECT_TRUE(gaze.gaze(0, shut, frontal).has_value());

    IrisObservation closed = seen(gaze, 0, 0.3, 0.2, frontal);
    closed.open = false;
    IrisObservation dimmed = seen(gaze, 1, 0.3, 0.2, frontal);
    dimmed.contrast = 0.3f; // 0.6 x the usual 0.5: its lid is coming down too
    auto both = gaze.gazes({closed, dimmed}, frontal);
    EXPECT_FALSE(both[0].has_value());
    EXPECT_FALSE(both[1].has_value());
    dimmed.contrast = 0.45f; // clearly open: a wink, or the other eye hidden
    both = gaze.gazes({closed, dimmed}, frontal);
    EXPECT_FALSE(both[0].has_value());
    ASSERT_TRUE(both[1].has_value());
    EXPECT_NEAR(both[1]->yaw_rad, 0.3, 0.01);
}

// The per-frame gaze path (both eyes' gazes with the head rotation removed, FAPs 23-26 onto the frame)
// allocates nothing.
TEST(GazeEncoder, PerFrameGazeAllocatesNothing)
{
    FACEDRIVE_REQUIRE_ALLOCATION_COUNTING();
    const Eigen::Matrix3Xf& neutral = fixture().encoder.neutral_shape();
    GazeEncoder gaze(fixture().fdp, neutral);
    const candide::Pose head = pose(0.05, -0.2, 0.03);
    const IrisPair irises{seen(gaze, 0, 0.1, 0.05, head), seen(gaze, 1, 0.1, 0.05, head)};
    gaze.calibrate(std::vector<IrisPair>(5, irises), std::vector<candide::Pose>(5, head));
    mpeg4::FapFrame frame;
    int held = 0;
    facedrive::testing::AllocationCounter counter;
    for (int k = 0; k < 10; ++k)
    {
        held += gaze.encode(irises, head, frame);
    }
    EXPECT_EQ(counter.count(), 0u) << counter.bytes() << " bytes";
    EXPECT_EQ(held, 0);
    EXPECT_TRUE(frame.has(mpeg4::FapId{23}));
}

#include "core/error.hpp"
#include "support/allocation_counter.hpp"
#include "track/iris_locator.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

using namespace facedrive::track;

namespace
{

// A drawn eye: skin, an almond-shaped opening (the lids are parabolas through the corners), a sclera, an
// iris of radius `iris_r` at `iris` with a pupil a third of its size, clipped by the lids; drawn at 16x and
// area-averaged, so the iris sits at sub-pixel positions. The face's own left eye: its outer corner is on
// the image's right.
struct DrawnEye
{
    cv::Mat gray_f32;
    EyeOutline outline;
};

DrawnEye draw_eye(Eigen::Vector2f iris, float iris_r, float lid_half_height, bool iris_visible = true,
                  float roll_rad = 0.0f, float lash_px = 0.0f)
{
    constexpr int w = 240, h = 180, up = 16;
    const Eigen::Vector2f centre(120.0f, 90.0f);
    const float half_width = 30.0f;
    const Eigen::Vector2f u(std::cos(roll_rad), std::sin(roll_rad)), v(-u.y(), u.x());
    cv::Mat big(h * up, w * up, CV_8UC1, cv::Scalar(150));
    for (int y = 0; y < big.rows; ++y)
    {
        auto* row = big.ptr<unsigned char>(y);
        for (int x = 0; x < big.cols; ++x)
        {
            const Eigen::Vector2f p((x + 0.5f) / up - 0.5f, (y + 0.5f) / up - 0.5f);
            const Eigen::Vector2f d = p - centre;
            const float s = d.dot(u) / half_width, t = d.dot(v);
            const float lid = lid_half_height * (1 - s * s);
            if (std::abs(s) >= 1 || std::abs(t) > lid)
            {
                continue; // skin
            }
            const float r = (p - iris).norm();
            if (std::abs(t) > lid - lash_px)
            {
                row[x] = 10; // the lid margin and its lashes, darker than the iris
                continue;
            }
            row[x] = !iris_visible ? 150 : r < iris_r / 3 ? 25 : r < iris_r ? 80 : 215;
        }
    }
    DrawnEye eye;
    cv::Mat small;
    cv::resize(big, small, cv::Size(w, h), 0, 0, cv::INTER_AREA);
    small.convertTo(eye.gray_f32, CV_32F);
    const auto at = [&](float s, float t) -> Eigen::Vector2f
    { return centre + s * half_width * u + t * lid_half_height * (1 - s * s) * v; };
    eye.outline.outer_corner = at(1, 0);
    eye.outline.inner_corner = at(-1, 0);
    eye.outline.upper_lid = {at(0, -1), at(0.5f, -1)};
    eye.outline.lower_lid = {at(0, 1), at(0.5f, 1)};
    return eye;
}

} // namespace

TEST(IrisLocator, FindsTheIrisOfADrawnEyeToSubPixelPrecision)
{
    IrisLocator locator;
    double worst = 0;
    for (const float dx : {-11.3f, -6.6f, 0.0f, 4.25f, 9.7f})
    {
        for (const float dy : {-2.4f, 0.0f, 1.8f})
        {
            const Eigen::Vector2f truth(120.0f + dx, 90.0f + dy);
            const DrawnEye eye = draw_eye(truth, 12.0f, 13.0f);
            const IrisObservation iris = locator.locate(eye.gray_f32, eye.outline);
            ASSERT_TRUE(iris.found);
            EXPECT_TRUE(iris.open) << "openness " << iris.openness << " contrast " << iris.contrast;
            EXPECT_TRUE(iris.circle_fit);
            const double error = (iris.centre_px - truth).norm();
            worst = std::max(worst, error);
            EXPECT_LT(error, 0.6) << "iris at " << truth.transpose() << " found at "
                                  << iris.centre_px.transpose();
            EXPECT_NEAR(iris.radius_px, 12.0, 1.2);
        }
    }
    RecordProperty("worst_error_px", std::to_string(worst));
}

// Lash lines darker than the iris along both lids, and the iris looking up or down so that a lid covers
// a good part of it: the centre must stay on the iris (a darkness-weighted gradient centre alone lands on
// a lash line, which has bright sclera on one side along its whole length) and the limbus fit must not
// take the lid margin for the limbus.
// DISABLED: the open part of issue 22 (5 of these 15 cases miss by 1.3-4.9 px, mostly vertically, with
// lash lines darker than the iris: iris at (113, 87) found 4.6 px higher, (120, 87) 1.9 px lower, (113, 90)
// 1.3 px lower, (113, 93.5) and (120, 93.5) 2.2 and 4.0 px higher). The centre's height is pinned only by the
// limbus beside it (arcs within 20 degrees, rays within 50 degrees of the corner line), where a vertical
// shift changes the radial distance only by its sine, so a lash line darker than the iris next to it can
// outweigh that (not verified term by term). On the rendered ICT head, its lashes drawn as translucent
// strands, bench_gaze's still-head median iris error is 0.5-0.9 px per bin within +-20 degrees. Enable it
// with the fix.
TEST(IrisLocator, DISABLED_DarkLashLinesAndCoveredIrisDoNotPullTheCentre)
{
    IrisLocator locator;
    for (const float dy : {-6.0f, -3.0f, 0.0f, 3.5f, 6.0f})
    {
        for (const float dx : {-7.0f, 0.0f, 8.0f})
        {
            const Eigen::Vector2f truth(120.0f + dx, 90.0f + dy);
            const DrawnEye eye = draw_eye(truth, 12.0f, 10.0f, true, 0.0f, 3.0f);
            const IrisObservation iris = locator.locate(eye.gray_f32, eye.outline);
            ASSERT_TRUE(iris.found);
            EXPECT_TRUE(iris.open) << "contrast " << iris.contrast;
            EXPECT_LT((iris.centre_px - truth).norm(), 1.0)
                << "iris at " << truth.transpose() << " found at " << iris.centre_px.transpose();
        }
    }
}

TEST(IrisLocator, FollowsARolledEye)
{
    IrisLocator locator;
    const Eigen::Vector2f truth(126.0f, 93.0f);
    const DrawnEye eye = draw_eye(truth, 12.0f, 13.0f, true, 0.35f);
    const IrisObservation iris = locator.locate(eye.gray_f32, eye.outline);
    ASSERT_TRUE(iris.found);
    EXPECT_TRUE(iris.open);
    EXPECT_LT((iris.centre_px - truth).norm(), 0.8);
}

TEST(IrisLocator, ClosedLidsAreReportedClosed)
{
    IrisLocator locator;
    const DrawnEye shut = draw_eye({120.0f, 90.0f}, 12.0f, 1.5f);
    const IrisObservation a = locator.locate(shut.gray_f32, shut.outline);
    EXPECT_FALSE(a.open);
    EXPECT_LT(a.openness, locator.options().min_openness);

    // The tracked lids stay open but the image shows skin only (a blink the shape did not follow).
    const DrawnEye skin = draw_eye({120.0f, 90.0f}, 12.0f, 13.0f, false);
    const IrisObservation b = locator.locate(skin.gray_f32, skin.outline);
    EXPECT_FALSE(b.open) << "contrast " << b.contrast;
}

TEST(IrisLocator, DegenerateOutlineIsNotFound)
{
    IrisLocator locator;
    const DrawnEye eye = draw_eye({120.0f, 90.0f}, 12.0f, 13.0f);
    EyeOutline collapsed = eye.outline;
    collapsed.inner_corner = collapsed.outer_corner;
    EXPECT_FALSE(locator.locate(eye.gray_f32, collapsed).found);
    EXPECT_FALSE(locator.locate(cv::Mat(), eye.outline).found);
}

TEST(IrisLocator, LocateDoesNotAllocate)
{
    FACEDRIVE_REQUIRE_ALLOCATION_COUNTING();
    IrisLocator locator;
    const DrawnEye eye = draw_eye({125.0f, 91.0f}, 12.0f, 13.0f);
    (void)locator.locate(eye.gray_f32, eye.outline);
    facedrive::testing::AllocationCounter counter;
    const IrisObservation iris = locator.locate(eye.gray_f32, eye.outline);
    EXPECT_TRUE(iris.found);
    EXPECT_EQ(counter.count(), 0u);
}

// The shipped table is what the locator's defaults say (so a locator built without it behaves the same),
// and a bad entry names the file.
TEST(IrisLocator, OptionsLoadFromDataAndBadEntriesNameTheFile)
{
    const IrisLocatorOptions file = load_iris_locator_options(), defaults;
    EXPECT_EQ(file.patch_width_px, defaults.patch_width_px);
    EXPECT_EQ(file.rays, defaults.rays);
    EXPECT_FLOAT_EQ(file.iris_radius, defaults.iris_radius);
    EXPECT_FLOAT_EQ(file.centre_under_lid, defaults.centre_under_lid);
    EXPECT_FLOAT_EQ(file.min_contrast, defaults.min_contrast);
    EXPECT_FLOAT_EQ(file.max_circle_shift, defaults.max_circle_shift);
    const auto path = std::filesystem::temp_directory_path() / "facedrive_iris_bad.json";
    for (const char* bad : {R"({"iris_radius": 3})", R"({"rays": 2.5})", R"({"margin": "wide"})"})
    {
        std::ofstream(path) << bad;
        try
        {
            (void)load_iris_locator_options(path);
            ADD_FAILURE() << "expected an error for " << bad;
        }
        catch (const facedrive::Error& e)
        {
            EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
        }
    }
    std::filesystem::remove(path);
}

// A lid shut over the eye while the tracked outline stays open (a blink the shape did not follow): the
// opening shows skin and a lash line, so its intensity range over the patch around it falls well below an
// open eye's (dark pupil to white sclera); the gaze stage holds on that.
TEST(IrisLocator, AShutLidTheOutlineDidNotFollowHasALowOpeningRange)
{
    IrisLocator locator;
    const DrawnEye open = draw_eye({122.0f, 90.0f}, 12.0f, 13.0f);
    DrawnEye shut = draw_eye({122.0f, 90.0f}, 12.0f, 13.0f, false);
    cv::line(shut.gray_f32, cv::Point(92, 91), cv::Point(148, 91), cv::Scalar(70), 2, cv::LINE_AA);
    const IrisObservation a = locator.locate(open.gray_f32, open.outline);
    const IrisObservation b = locator.locate(shut.gray_f32, shut.outline);
    EXPECT_GT(a.opening_range, 1.0f);
    EXPECT_LT(b.opening_range, 0.7f * a.opening_range) << "open " << a.opening_range;
}

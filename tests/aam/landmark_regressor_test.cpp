// The landmark refinement (aam/landmark_regressor.hpp) on Cootes' annotated stills: trained on 13, it
// brings the other 6 closer to their markup from an expression-free start, and refining allocates nothing
// once the regressor has run.
#include "aam/landmark_regressor.hpp"
#include "aam/similarity.hpp"
#include "core/assets.hpp"
#include "core/error.hpp"
#include "core/pts_file.hpp"
#include "support/allocation_counter.hpp"

#include <algorithm>
#include <filesystem>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

namespace fs = std::filesystem;
using namespace facedrive;

namespace
{

struct Stills
{
    std::vector<cv::Mat> images;
    std::vector<Eigen::Matrix2Xf> points;
};

Stills load_cootes()
{
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(asset_path("faces/cootes")))
    {
        if (entry.path().extension() == ".pts" && entry.path().stem().extension() == ".58")
        {
            files.push_back(entry.path());
        }
    }
    std::sort(files.begin(), files.end());
    Stills out;
    for (const fs::path& pts : files)
    {
        fs::path png = pts.parent_path() / pts.stem().stem();
        png += ".png";
        cv::Mat gray = cv::imread(png.string(), cv::IMREAD_GRAYSCALE);
        cv::Mat f32;
        gray.convertTo(f32, CV_32F);
        out.images.push_back(f32);
        out.points.push_back(read_pts(pts));
    }
    return out;
}

// Mean point distance in px.
double mean_error_px(const Eigen::Matrix2Xf& a, const Eigen::Matrix2Xf& b)
{
    return static_cast<double>((a - b).colwise().norm().mean());
}

} // namespace

TEST(LandmarkRegressor, IntegrationLowersHeldOutErrorAndRefinesWithoutAllocating)
{
    const Stills all = load_cootes();
    ASSERT_EQ(all.images.size(), 19u);
    Stills train, test;
    for (std::size_t i = 0; i < all.images.size(); ++i)
    {
        Stills& to = i % 3 == 1 ? test : train;
        to.images.push_back(all.images[i]);
        to.points.push_back(all.points[i]);
    }
    aam::LandmarkRegressorOptions options;
    options.starts_per_image = 30; // test time; the benchmark uses the default
    aam::LandmarkRegressor regressor = aam::train_landmark_regressor(train.images, train.points, options);
    ASSERT_EQ(regressor.columns().size(), 58u);
    ASSERT_EQ(regressor.stages().size(), static_cast<std::size_t>(options.stages));

    // Start: the training mean shape placed on the held-out markup by a similarity, so only the held-out
    // expression is left to find.
    double before = 0, after = 0;
    for (std::size_t i = 0; i < test.images.size(); ++i)
    {
        const aam::Similarity place = aam::align_similarity(regressor.mean(), test.points[i]);
        Eigen::Matrix2Xf marks = place.apply(regressor.mean());
        before += mean_error_px(marks, test.points[i]);
        regressor.refine(test.images[i], marks);
        after += mean_error_px(marks, test.points[i]);
    }
    before /= static_cast<double>(test.images.size());
    after /= static_cast<double>(test.images.size());
    // Measured: 6.24 px -> 3.81 px (mean over the 6 held-out stills; 0.61 of the start).
    EXPECT_LT(after, 0.75 * before) << "before " << before << " px, after " << after << " px";

    FACEDRIVE_REQUIRE_ALLOCATION_COUNTING();
    Eigen::Matrix2Xf marks = test.points[0];
    regressor.refine(test.images[0], marks);
    facedrive::testing::AllocationCounter counter;
    regressor.refine(test.images[1], marks);
    EXPECT_EQ(counter.count(), 0u);
}

TEST(LandmarkRegressor, RejectsTooFewImages)
{
    const cv::Mat image(8, 8, CV_32F, cv::Scalar(0));
    const std::vector<cv::Mat> images{image};
    const std::vector<Eigen::Matrix2Xf> points{Eigen::Matrix2Xf::Zero(2, 5)};
    EXPECT_THROW((void)aam::train_landmark_regressor(images, points), Error);
}

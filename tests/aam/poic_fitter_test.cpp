#include "aam/poic_fitter.hpp"
#include "aam/train.hpp"
#include "support/allocation_counter.hpp"
#include "synthetic_face.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace facedrive::aam
{
namespace
{

constexpr float half_size = 40.0f;

struct Trained
{
    testing::GridMesh mesh = testing::grid_mesh(6, 6, 16.0f);
    AamModel model;
};

// A model of the synthetic face trained on 12 images (varied pose, "jaw" and "shear").
const Trained& trained()
{
    static const Trained t = []
    {
        Trained out;
        std::mt19937 rng(11);
        std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
        std::vector<TrainingSample> samples;
        for (int i = 0; i < 12; ++i)
        {
            const Similarity pose = Similarity::from_scale_angle(1.0f + 0.1f * unit(rng), 0.1f * unit(rng),
                                                                 100 + 5 * unit(rng), 90 + 5 * unit(rng));
            TrainingSample sample;
            sample.shape = pose.apply(testing::deformed(out.mesh, 10 * unit(rng), 7 * unit(rng)));
            sample.image = testing::render(out.mesh.vertices, sample.shape, out.mesh.triangles,
                                           cv::Size(200, 180), half_size, 0.3f * unit(rng));
            samples.push_back(sample);
        }
        TrainingOptions options;
        options.shape.mean_width_px = 70;
        options.shape.retained_variance = 0.98;
        options.levels = 2;
        out.model = train_model(samples, out.mesh.triangles, options);
        return out;
    }();
    return t;
}

float rms_px(const Eigen::Matrix2Xf& a, const Eigen::Matrix2Xf& b)
{
    return std::sqrt((a - b).squaredNorm() / static_cast<float>(a.cols()));
}

// Images synthesised at known model parameters; the fitter starts from perturbed ones (a few pixels of
// translation, 8% scale, 0.08 rad, 1.5 sd of shape) and must recover the true shape to within 0.5 px, with
// each fitting algorithm.
void expect_recovery(FitAlgorithm algorithm, float huber)
{
    const Trained& t = trained();
    PoicFitter fitter(t.model);
    const ShapeModel& shape = t.model.levels[0].shape;
    ASSERT_GE(shape.mode_count(), 2);
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
    int recovered = 0;
    const int trials = 10;
    for (int trial = 0; trial < trials; ++trial)
    {
        FitParams truth;
        truth.pose = Similarity::from_scale_angle(1.25f + 0.1f * unit(rng), 0.1f * unit(rng),
                                                  110 + 10 * unit(rng), 95 + 10 * unit(rng));
        truth.shape = Eigen::VectorXf::Zero(shape.mode_count());
        truth.shape(0) = 1.5f * unit(rng) * std::sqrt(shape.variances(0));
        truth.shape(1) = 1.5f * unit(rng) * std::sqrt(shape.variances(1));
        const Eigen::Matrix2Xf true_shape = fitter.shape_for(truth);
        // The synthetic face (its texture fixed to the mesh vertices) rendered through the true shape.
        const cv::Mat image =
            testing::render(t.mesh.vertices, true_shape, t.mesh.triangles, cv::Size(220, 200), half_size);

        FitParams start = truth;
        start.pose = Similarity::from_scale_angle(
            truth.pose.scale() * (1 + 0.08f * unit(rng)), truth.pose.angle_rad() + 0.08f * unit(rng),
            truth.pose.tx + 4 * unit(rng), truth.pose.ty + 4 * unit(rng));
        start.shape(0) += 1.5f * unit(rng) * std::sqrt(shape.variances(0));
        start.shape(1) += 1.5f * unit(rng) * std::sqrt(shape.variances(1));
        const float start_error = rms_px(fitter.shape_for(start), true_shape);

        FitOptions options;
        options.algorithm = algorithm;
        options.huber = huber;
        options.max_iterations = {20, 20};
        options.min_shape_change_px = 0.01f;
        const FitResult result = fitter.fit(image, start, options);
        const float error = rms_px(result.shape, true_shape);
        std::cout << "trial " << trial << ": start " << start_error << " px -> " << error << " px, "
                  << result.iterations << " iterations, residual " << result.quality.residual << ", status "
                  << static_cast<int>(result.status) << "\n";
        EXPECT_NE(result.status, FitStatus::Diverged);
        recovered += error < 0.5f ? 1 : 0;
        if (error < 0.5f)
        {
            EXPECT_LT(result.quality.residual, 0.3f);
            EXPECT_GT(result.quality.score, 0.6f);
        }
    }
    EXPECT_GE(recovered, trials - 1);
}

TEST(PoicFitter, RecoversKnownParametersFromAPerturbedStart)
{
    expect_recovery(FitAlgorithm::ProjectOut, 0);
}

TEST(PoicFitter, SimultaneousRecoversKnownParametersFromAPerturbedStart)
{
    expect_recovery(FitAlgorithm::Simultaneous, 0);
}

TEST(PoicFitter, RobustSimultaneousRecoversKnownParametersFromAPerturbedStart)
{
    expect_recovery(FitAlgorithm::Simultaneous, 1.345f);
}

TEST(PoicFitter, UnrelatedImageGivesPoorQuality)
{
    const Trained& t = trained();
    PoicFitter fitter(t.model);
    cv::Mat noise(200, 220, CV_32FC1);
    cv::randu(noise, 0, 255);
    const FitResult result = fitter.fit(noise, FitParams{Similarity::from_scale_angle(1.2f, 0, 110, 95), {}});
    EXPECT_GT(result.quality.residual, 0.6f);
    EXPECT_LT(result.quality.score, 0.3f);
}

TEST(PoicFitter, ParamsAndShapesConvertBothWays)
{
    const Trained& t = trained();
    const PoicFitter fitter(t.model);
    FitParams params = fitter.start_from_box(cv::Rect(60, 50, 100, 100));
    params.shape(0) = 1.0f;
    const FitParams back = fitter.params_for(fitter.shape_for(params));
    EXPECT_NEAR(back.pose.scale(), params.pose.scale(), 1e-4f);
    EXPECT_NEAR(back.pose.tx, params.pose.tx, 1e-3f);
    EXPECT_NEAR(back.shape(0), 1.0f, 1e-3f);
}

// Tracking: each frame's fit starts from the previous one's and writes into the same FitResult; after the
// first frame has sized every buffer, nothing is allocated (the per-frame claim of poic_fitter.hpp), and the
// face moving across the image (the pyramid's region following it) changes nothing in that.
TEST(PoicFitter, TrackingFitAllocatesNothingAfterTheFirstFrame)
{
    FACEDRIVE_REQUIRE_ALLOCATION_COUNTING();
    const Trained& t = trained();
    PoicFitter fitter(t.model);
    std::vector<cv::Mat> frames;
    std::vector<Eigen::Matrix2Xf> truths;
    for (int i = 0; i < 8; ++i)
    {
        FitParams truth;
        truth.pose =
            Similarity::from_scale_angle(1.2f, 0.02f * static_cast<float>(i), 90.0f + 4.0f * i, 95.0f);
        truth.shape = Eigen::VectorXf::Zero(t.model.levels[0].shape.mode_count());
        truths.push_back(fitter.shape_for(truth));
        frames.push_back(
            testing::render(t.mesh.vertices, truths.back(), t.mesh.triangles, cv::Size(240, 200), half_size));
    }
    FitOptions options;
    FitResult result;
    fitter.fit(frames[0], truths[0], options, result);
    std::size_t allocations = 0;
    for (std::size_t i = 1; i < frames.size(); ++i)
    {
        facedrive::testing::AllocationCounter counter;
        fitter.fit(frames[i], result.shape, options, result);
        allocations += counter.count();
        EXPECT_NE(result.status, FitStatus::Diverged) << "frame " << i;
        EXPECT_LT(rms_px(result.shape, truths[i]), 1.0f) << "frame " << i;
    }
    EXPECT_EQ(allocations, 0u);
}

// The lazy region pyramid equals the whole-image one wherever covers() says so, also after cover() has
// grown the region; and it does not claim the pixels next to an inner region edge.
TEST(ImagePyramid, RegionOctavesEqualTheWholeImagePyramidWhereCovered)
{
    cv::Mat image(181, 203, CV_32FC1);
    cv::randu(image, 0.0f, 255.0f);
    ImagePyramid whole;
    whole.build(image, 4);
    ImagePyramid region;
    region.build_region(image, 4, cv::Rect(64, 56, 96, 80));
    ASSERT_EQ(region.octave_count(), whole.octave_count());
    const auto check = [&](const char* when)
    {
        for (int o = 0; o < whole.octave_count(); ++o)
        {
            const cv::Mat& expected = whole.octave(o);
            const cv::Mat& actual = region.octave(o);
            ASSERT_EQ(actual.size(), expected.size()) << when << ", octave " << o;
            int covered = 0, uncovered = 0, wrong = 0;
            for (int y = 0; y + 1 < expected.rows; ++y)
            {
                for (int x = 0; x + 1 < expected.cols; ++x)
                {
                    if (!region.covers(o, cv::Rect2f(static_cast<float>(x), static_cast<float>(y), 0, 0)))
                    {
                        ++uncovered;
                        continue;
                    }
                    ++covered;
                    wrong += actual.at<float>(y, x) != expected.at<float>(y, x) ||
                                     actual.at<float>(y + 1, x + 1) != expected.at<float>(y + 1, x + 1)
                                 ? 1
                                 : 0;
                }
            }
            EXPECT_GT(covered, 0) << when << ", octave " << o;
            EXPECT_GT(uncovered, 0) << when << ", octave " << o;
            EXPECT_EQ(wrong, 0) << when << ", octave " << o;
        }
    };
    check("first region");
    EXPECT_FALSE(region.covers(0, cv::Rect2f(20, 30, 10, 10)));
    EXPECT_TRUE(region.cover(cv::Rect2f(20, 30, 10, 10), 4));
    EXPECT_TRUE(region.covers(0, cv::Rect2f(20, 30, 10, 10)));
    EXPECT_FALSE(region.cover(cv::Rect2f(22, 32, 5, 5), 0)); // already inside: nothing to grow
    check("grown region");
}

} // namespace
} // namespace facedrive::aam

namespace facedrive::aam
{
namespace
{

// An 8-bit image (converted over the face region only) fits exactly as its float copy does.
TEST(ImagePyramid, EightBitInputFitsAsItsFloatCopy)
{
    const Trained& t = trained();
    PoicFitter fitter(t.model);
    FitParams truth;
    truth.pose = Similarity::from_scale_angle(1.2f, 0.05f, 104.0f, 96.0f);
    truth.shape = Eigen::VectorXf::Zero(t.model.levels[0].shape.mode_count());
    const Eigen::Matrix2Xf shape = fitter.shape_for(truth);
    cv::Mat image_u8;
    testing::render(t.mesh.vertices, shape, t.mesh.triangles, cv::Size(240, 200), half_size)
        .convertTo(image_u8, CV_8U);
    cv::Mat image_f32;
    image_u8.convertTo(image_f32, CV_32F);
    FitParams start = truth;
    start.pose.tx += 3;
    const FitResult from_u8 = fitter.fit(image_u8, start);
    const FitResult from_f32 = fitter.fit(image_f32, start);
    EXPECT_EQ(from_u8.iterations, from_f32.iterations);
    EXPECT_EQ((from_u8.shape - from_f32.shape).cwiseAbs().maxCoeff(), 0.0f);
    EXPECT_LT(rms_px(from_u8.shape, shape), 0.5f);
}

// The allocation-free pyr_down gives cv::pyrDown's values to float rounding (its SIMD body adds the taps
// in another order: 1 ulp at most), odd and even sizes, borders included.
TEST(ImagePyramid, PyrDownEqualsOpenCvs)
{
    for (const cv::Size size : {cv::Size(37, 29), cv::Size(64, 48), cv::Size(5, 3)})
    {
        cv::Mat image(size, CV_32FC1);
        cv::randu(image, 0.0f, 255.0f);
        cv::Mat expected;
        cv::pyrDown(image, expected);
        cv::Mat actual((size.height + 1) / 2, (size.width + 1) / 2, CV_32FC1);
        std::vector<float> rows;
        pyr_down(image, actual, rows);
        EXPECT_LE(cv::norm(actual, expected, cv::NORM_INF), 1e-4) << size;
    }
}

} // namespace
} // namespace facedrive::aam

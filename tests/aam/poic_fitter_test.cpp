#include "aam/poic_fitter.hpp"
#include "aam/train.hpp"
#include "synthetic_face.hpp"

#include <gtest/gtest.h>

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

} // namespace
} // namespace facedrive::aam

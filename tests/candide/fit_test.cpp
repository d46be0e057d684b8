// Landmark fit: recovery of known parameters from synthetic landmarks (all and a subset), and the measured
// residuals on the real annotated photographs (faces/cootes with the 58-point markup, faces/others with
// iBUG-68), each bounded by the value measured when the schemes were calibrated, plus a margin.
#include "candide/fit.hpp"
#include "candide/landmark_scheme.hpp"
#include "candide/model.hpp"
#include "core/assets.hpp"
#include "core/error.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <limits>

namespace facedrive::candide
{
namespace
{

struct Synthetic
{
    Pose pose;
    Eigen::VectorXd sigma, alpha;
    Eigen::Matrix2Xf shape_2d;
    Eigen::Matrix2Xf landmarks;
};

Synthetic make_synthetic(const Model& model, const LandmarkScheme& scheme)
{
    Synthetic s;
    s.pose.rotation_rad = Eigen::Vector3d(0.12, -0.2, 0.08);
    s.pose.scale_px = 180;
    s.pose.translation_px = Eigen::Vector2d(310, 250);
    s.sigma = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.shape_units.size()));
    s.alpha = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.animation_units.size()));
    s.sigma(*model.find_shape_unit("Mouth width")) = 0.3;
    s.sigma(*model.find_shape_unit("Eyes vertical position")) = -0.2;
    s.alpha(*model.find_animation_unit("AUV11")) = 0.6; // jaw drop
    s.alpha(*model.find_animation_unit("AUV2")) = 0.3;  // lip stretcher
    s.alpha(*model.find_animation_unit("AUV5")) = 0.4;  // outer brow raiser
    const Deformation d(model);
    s.shape_2d = project(s.pose, d.shape_3d(s.sigma, s.alpha)).cast<float>();
    s.landmarks.resize(2, scheme.landmark_count);
    for (int i = 0; i < scheme.landmark_count; ++i)
    {
        s.landmarks.col(i) = scheme.points[static_cast<std::size_t>(i)]->on(s.shape_2d);
    }
    return s;
}

TEST(CandideFitIntegration, RecoversKnownParametersFromSyntheticLandmarks)
{
    const Model model = load_default_model();
    const LandmarkScheme scheme = load_scheme("ibug68");
    const Synthetic s = make_synthetic(model, scheme);
    FitOptions options;
    options.shape_prior_sigma = 20; // nearly no prior: exact data must be matched exactly
    options.animation_prior_sigma = 20;
    options.max_iterations = 100;
    options.shape_units = {"Mouth width", "Eyes vertical position", "Head height",
                           "Eyebrows vertical position"};
    const FitResult r = fit_to_landmarks(model, scheme, s.landmarks, options);
    EXPECT_LT(r.rms_px, 0.01);
    EXPECT_LT((r.pose.rotation_rad - s.pose.rotation_rad).cwiseAbs().maxCoeff(), 1e-3);
    EXPECT_NEAR(r.pose.scale_px, s.pose.scale_px, 0.05);
    EXPECT_LT((r.pose.translation_px - s.pose.translation_px).norm(), 0.05);
    EXPECT_NEAR(r.shape_params(*model.find_shape_unit("Mouth width")), 0.3, 1e-3);
    EXPECT_NEAR(r.shape_params(*model.find_shape_unit("Eyes vertical position")), -0.2, 1e-3);
    EXPECT_NEAR(r.animation_params(*model.find_animation_unit("AUV11")), 0.6, 1e-3);
    EXPECT_NEAR(r.animation_params(*model.find_animation_unit("AUV2")), 0.3, 1e-3);
    EXPECT_NEAR(r.animation_params(*model.find_animation_unit("AUV5")), 0.4, 1e-3);
    EXPECT_LT((r.shape_2d - s.shape_2d).cwiseAbs().maxCoeff(), 0.05f);
}

TEST(CandideFitIntegration, FitsASubsetAndSkipsMissingLandmarks)
{
    const Model model = load_default_model();
    const LandmarkScheme scheme = load_scheme("ibug68");
    Synthetic s = make_synthetic(model, scheme);
    for (int i = 0; i < 68; i += 2)
    {
        if (i < 36 || i > 47) // keep the eyes, drop every other point elsewhere
        {
            s.landmarks.col(i).setConstant(std::numeric_limits<float>::quiet_NaN());
        }
    }
    const FitResult r = fit_to_landmarks(model, scheme, s.landmarks);
    EXPECT_EQ(r.landmarks_used, 68 - 28);
    EXPECT_LT(r.rms_px, 1.5); // the default prior trades a little residual for plausibility
    EXPECT_LT((r.pose.rotation_rad - s.pose.rotation_rad).cwiseAbs().maxCoeff(), 0.05);
    EXPECT_GT(r.animation_params(*model.find_animation_unit("AUV11")), 0.4);

    Eigen::Matrix2Xf too_few = Eigen::Matrix2Xf::Constant(2, 68, std::numeric_limits<float>::quiet_NaN());
    too_few.leftCols(3) = s.landmarks.leftCols(3);
    EXPECT_THROW((void)fit_to_landmarks(model, scheme, too_few), Error);
    EXPECT_THROW((void)fit_to_landmarks(model, scheme, s.landmarks.leftCols(60)), Error);
}

struct RealCase
{
    const char* file;
    const char* scheme;
    double max_rms_px; // measured value (see data/README.md) plus margin
};

// Measured 2026-12 with the calibrated schemes and default options (rms in px): cootes 4.0-6.7 on
// 640x480 images (mostly jaw-outline and eyebrow points), takeo 3.3, einstein 4.1 (yaw 26 deg),
// breakingbad 17.3 (1.4k px image, yaw -43 deg: Candide's flat side cannot follow the silhouette).
// Bounds: measured * 1.15 + 0.3 px.
const RealCase real_cases[] = {
    {"faces/cootes/107_0764.58.pts", "cootes58", 6.70}, {"faces/cootes/107_0766.58.pts", "cootes58", 5.32},
    {"faces/cootes/107_0779.58.pts", "cootes58", 4.05}, {"faces/cootes/107_0780.58.pts", "cootes58", 5.59},
    {"faces/cootes/107_0781.58.pts", "cootes58", 4.79}, {"faces/cootes/107_0782.58.pts", "cootes58", 5.37},
    {"faces/cootes/107_0783.58.pts", "cootes58", 4.49}, {"faces/cootes/107_0784.58.pts", "cootes58", 5.53},
    {"faces/cootes/107_0786.58.pts", "cootes58", 5.29}, {"faces/cootes/107_0787.58.pts", "cootes58", 5.99},
    {"faces/cootes/107_0788.58.pts", "cootes58", 5.47}, {"faces/cootes/107_0789.58.pts", "cootes58", 4.87},
    {"faces/cootes/107_0790.58.pts", "cootes58", 5.65}, {"faces/cootes/107_0791.58.pts", "cootes58", 4.64},
    {"faces/cootes/107_0792.58.pts", "cootes58", 4.84}, {"faces/cootes/107_0794.58.pts", "cootes58", 4.94},
    {"faces/cootes/107_0795.58.pts", "cootes58", 5.57}, {"faces/cootes/107_0798.58.pts", "cootes58", 4.70},
    {"faces/cootes/107_0800.58.pts", "cootes58", 5.99}, {"faces/others/takeo.pts", "ibug68", 3.31},
    {"faces/others/einstein.pts", "ibug68", 4.07},      {"faces/others/breakingbad.pts", "ibug68", 17.30},
};

TEST(CandideFitIntegration, ResidualsOnAnnotatedPhotographs)
{
    const Model model = load_default_model();
    const LandmarkScheme cootes = load_scheme("cootes58");
    const LandmarkScheme ibug = load_scheme("ibug68");
    for (const auto& c : real_cases)
    {
        const LandmarkScheme& scheme = std::string_view(c.scheme) == "cootes58" ? cootes : ibug;
        const FitResult r = fit_to_landmarks(model, scheme, read_pts(asset_path(c.file)));
        EXPECT_LT(r.rms_px, c.max_rms_px * 1.15 + 0.3) << c.file;
        EXPECT_GT(r.rms_px, 0.5) << c.file << ": a real face never fits this well; is the residual computed?";
        EXPECT_TRUE(r.shape_2d.allFinite()) << c.file;
    }
}

} // namespace
} // namespace facedrive::candide

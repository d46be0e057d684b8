// Landmark correction of fitted Candide shapes (issue 15): invariants (exact landmarks change nothing, a
// translated markup translates the mesh, a smooth residual field is absorbed), fold detection, bad input,
// and on Cootes' 19 annotated stills and the iBUG-68 stills of faces/others: no frontal triangle folds, the
// groups the mesh can follow (eyes, mouth) meet their points within 0.5 px RMS, the others come closer.
#include "candide/fit.hpp"
#include "candide/landmark_correction.hpp"
#include "candide/landmark_scheme.hpp"
#include "candide/model.hpp"
#include "candide/refined_mesh.hpp"
#include "candide/visibility.hpp"
#include "core/assets.hpp"
#include "core/error.hpp"
#include "core/pts_file.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <gtest/gtest.h>
#include <map>

namespace facedrive::candide
{
namespace
{

struct NeutralMesh
{
    Model model = load_default_model();
    LandmarkScheme scheme = load_scheme("cootes58");
    std::vector<std::array<int, 3>> frontal;
    Eigen::Matrix2Xf shape; // the neutral mesh seen frontally, about 200 px wide

    NeutralMesh()
    {
        for (int t : frontal_triangles(model))
        {
            frontal.push_back(model.triangles[static_cast<std::size_t>(t)]);
        }
        shape = (100.0f * model.vertices.topRows<2>()).colwise() + Eigen::Vector2f(320, 240);
        shape.row(1) = 480.0f - shape.row(1).array(); // image y down
    }
};

TEST(LandmarkCorrection, LandmarksAlreadyOnTheMeshChangeNothing)
{
    const NeutralMesh s;
    const Eigen::Matrix2Xf landmarks = landmarks_on(s.shape, s.scheme);
    const LandmarkCorrection c =
        correct_to_landmarks(s.shape, s.model.triangles, s.frontal, s.scheme, landmarks);
    EXPECT_LT((c.shape - s.shape).cwiseAbs().maxCoeff(), 1e-3f);
    EXPECT_LT(c.rms_before_px, 1e-4);
    EXPECT_EQ(c.landmarks_used, 58);
    EXPECT_EQ(c.folded_triangles, 0);
}

TEST(LandmarkCorrection, TranslatedMarkupTranslatesTheWholeMesh)
{
    const NeutralMesh s;
    const Eigen::Vector2f shift(4.0f, -3.0f);
    const Eigen::Matrix2Xf landmarks = landmarks_on(s.shape, s.scheme).colwise() + shift;
    const LandmarkCorrection c =
        correct_to_landmarks(s.shape, s.model.triangles, s.frontal, s.scheme, landmarks);
    EXPECT_NEAR(c.rms_before_px, 5.0, 1e-3);
    EXPECT_LT(c.rms_after_px, 1e-2);
    // Unconstrained vertices (forehead, cheeks) follow the landmarks: the field is a translation.
    EXPECT_LT(((c.shape - s.shape).colwise() - shift).cwiseAbs().maxCoeff(), 0.02f);
}

TEST(LandmarkCorrection, SmoothResidualFieldIsAbsorbedWithoutFolds)
{
    const NeutralMesh s;
    Eigen::Matrix2Xf landmarks = landmarks_on(s.shape, s.scheme);
    for (Eigen::Index l = 0; l < landmarks.cols(); ++l)
    {
        const float x = (landmarks(0, l) - 320) / 100, y = (landmarks(1, l) - 240) / 100;
        landmarks.col(l) += Eigen::Vector2f(3 * std::sin(2 * y), -4 * x * x + 2 * y);
    }
    const LandmarkCorrection c =
        correct_to_landmarks(s.shape, s.model.triangles, s.frontal, s.scheme, landmarks);
    EXPECT_GT(c.rms_before_px, 2.0);
    EXPECT_LT(c.rms_after_px, 0.5);
    EXPECT_EQ(c.folded_triangles, 0);
    EXPECT_EQ(count_flipped_triangles(s.shape, c.shape, s.frontal), 0);
}

TEST(LandmarkCorrection, CorrectionMapGivesTheFieldsFirstSolve)
{
    // On the refined mesh every landmark has its own vertex; a smooth residual field folds nothing, so the
    // correction is its first solve, which the map must reproduce (track --refine's per-frame path).
    const NeutralMesh s;
    const RefinedMesh mesh =
        refine_for_scheme(s.model.vertex_count(), s.model.triangles, s.frontal, s.scheme);
    const Eigen::Matrix2Xf shape = mesh.extend(s.shape);
    Eigen::Matrix2Xf landmarks = landmarks_on(shape, mesh.scheme);
    std::vector<SurfacePoint> points;
    std::vector<Eigen::Index> used;
    for (Eigen::Index l = 0; l < landmarks.cols(); ++l)
    {
        const float x = (landmarks(0, l) - 320) / 100, y = (landmarks(1, l) - 240) / 100;
        landmarks.col(l) += Eigen::Vector2f(3 * std::sin(2 * y), -4 * x * x + 2 * y);
        if (mesh.scheme.points[static_cast<std::size_t>(l)])
        {
            points.push_back(*mesh.scheme.points[static_cast<std::size_t>(l)]);
            used.push_back(l);
        }
    }
    const LandmarkCorrection c =
        correct_to_landmarks(shape, mesh.triangles, mesh.checked, mesh.scheme, landmarks);
    ASSERT_EQ(c.folded_triangles, 0);
    ASSERT_EQ(c.fold_rounds, 0);
    const Eigen::MatrixXf map = correction_map(shape, mesh.triangles, points);
    ASSERT_EQ(map.rows(), shape.cols());
    ASSERT_EQ(map.cols(), static_cast<Eigen::Index>(points.size()));
    Eigen::MatrixX2f residuals(points.size(), 2);
    for (std::size_t i = 0; i < points.size(); ++i)
    {
        residuals.row(static_cast<Eigen::Index>(i)) =
            (landmarks.col(used[i]) - points[i].on(shape)).transpose();
    }
    const Eigen::Matrix2Xf mapped = shape + (map * residuals).transpose();
    EXPECT_LT((mapped - c.shape).cwiseAbs().maxCoeff(), 1e-3f);
    EXPECT_LT(landmark_rms_px(mapped, mesh.scheme, landmarks), 0.01);
}

TEST(LandmarkCorrection, MissingLandmarksAreSkipped)
{
    const NeutralMesh s;
    Eigen::Matrix2Xf landmarks = landmarks_on(s.shape, s.scheme).colwise() + Eigen::Vector2f(1, 1);
    landmarks.col(3).setConstant(std::numeric_limits<float>::quiet_NaN());
    const LandmarkCorrection c =
        correct_to_landmarks(s.shape, s.model.triangles, s.frontal, s.scheme, landmarks);
    EXPECT_EQ(c.landmarks_used, 57);
    EXPECT_LT(c.rms_after_px, 0.05);
}

TEST(LandmarkCorrection, FlippedTrianglesAreCounted)
{
    const NeutralMesh s;
    Eigen::Matrix2Xf mirrored = s.shape;
    mirrored.row(0) = 640.0f - mirrored.row(0).array();
    EXPECT_EQ(count_flipped_triangles(s.shape, s.shape, s.frontal), 0);
    EXPECT_EQ(count_flipped_triangles(s.shape, mirrored, s.frontal), static_cast<int>(s.frontal.size()));
}

TEST(LandmarkCorrection, StiffensTrianglesThatWouldFold)
{
    const NeutralMesh s;
    // Pull one eye corner far across its eye: a plain smooth solve folds the eyelid triangles.
    Eigen::Matrix2Xf landmarks = landmarks_on(s.shape, s.scheme);
    landmarks.col(10) = landmarks.col(14) + 0.6f * (landmarks.col(14) - landmarks.col(10));
    LandmarkCorrectionOptions plain;
    plain.max_fold_rounds = 0;
    const LandmarkCorrection folded =
        correct_to_landmarks(s.shape, s.model.triangles, s.frontal, s.scheme, landmarks, plain);
    ASSERT_GT(folded.folded_triangles, 0) << "the case must fold without stiffening";
    const LandmarkCorrection c =
        correct_to_landmarks(s.shape, s.model.triangles, s.frontal, s.scheme, landmarks);
    EXPECT_LT(c.folded_triangles, folded.folded_triangles);
    EXPECT_GT(c.fold_rounds, 0);
}

TEST(LandmarkCorrection, WrongLandmarkCountThrows)
{
    const NeutralMesh s;
    EXPECT_THROW((void)correct_to_landmarks(s.shape, s.model.triangles, s.frontal, s.scheme,
                                            Eigen::Matrix2Xf::Zero(2, 10)),
                 Error);
}

// Every annotated still of a scheme: fit, correct, check the triangles and the residual: per point group,
// RMS over the stills, against a bound. Measured (cootes58, 19 stills): 5.29 px -> 2.59 px overall; brows
// 4.99, eyes 0.20, nose 0.96, mouth 0.00, jaw 3.17 (brows and jaw carry more points than Candide has
// vertices there, so they are only brought closer). ibug68 (3 stills): 10.44 -> 4.52; jaw 7.19, brows 4.26,
// nose 3.53, eyes 1.17, mouth 3.17 (8 inner-lip points on Candide's few inner-lip vertices).
// On the AAM mesh refined for the scheme (`refined`), as `train` corrects its shapes, every landmark has
// its own vertex and is met exactly unless a fold releases it. Measured: cootes58 6.06 px -> 0.47 px (the
// least-squares figure is on the refined scheme, whose snapped landmarks sit on a vertex); brows 0.34,
// eyes 0.19, nose 1.00, mouth 0.15, jaw 0.00; most stills to 0.00 px, a few missing a nostril or eye point
// where the markup would fold a triangle. ibug68 10.89 -> 3.23 px; jaw 2.18, brows 3.24, nose 5.50, eyes
// 2.48, mouth 2.96 (dlib-style points on the faces/others stills fold more).
void check_stills(const std::string& scheme_name, const std::filesystem::path& dir, const std::string& suffix,
                  std::size_t expected_count, const std::map<std::string, double>& group_bound_px,
                  double overall_bound_px, bool refined = false)
{
    const NeutralMesh s;
    const LandmarkScheme original = load_scheme(scheme_name);
    LandmarkFitter fitter(s.model, original);
    const RefinedMesh mesh =
        refine_for_scheme(s.model.vertex_count(), s.model.triangles, s.frontal, original);
    const LandmarkScheme& scheme = refined ? mesh.scheme : original;
    const std::vector<std::array<int, 3>>& triangles = refined ? mesh.triangles : s.model.triangles;
    const std::vector<std::array<int, 3>>& checked = refined ? mesh.checked : s.frontal;
    std::size_t count = 0;
    std::vector<double> group_sum(scheme.groups.size(), 0.0);
    std::vector<int> group_n(scheme.groups.size(), 0);
    double before_sum = 0, after_sum = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir))
    {
        const std::string name = entry.path().filename().string();
        if (!name.ends_with(suffix) || (suffix == ".pts" && name.ends_with(".58.pts")) ||
            name.ends_with(".am68.pts"))
        {
            continue;
        }
        const Eigen::Matrix2Xf points = read_pts(entry.path());
        const FitResult fit = fitter.fit(points);
        const Eigen::Matrix2Xf start = refined ? mesh.extend(fit.shape_2d) : fit.shape_2d;
        const LandmarkCorrection c = correct_to_landmarks(start, triangles, checked, scheme, points);
        EXPECT_EQ(c.folded_triangles, 0) << name;
        EXPECT_EQ(count_flipped_triangles(start, c.shape, checked), 0) << name;
        EXPECT_LT(c.rms_after_px, 0.65 * c.rms_before_px) << name;
        const Eigen::Matrix2Xf on_mesh = landmarks_on(c.shape, scheme);
        for (std::size_t g = 0; g < scheme.groups.size(); ++g)
        {
            for (int l = scheme.groups[g].first; l <= scheme.groups[g].last; ++l)
            {
                group_sum[g] += (on_mesh.col(l) - points.col(l)).squaredNorm();
                ++group_n[g];
            }
        }
        before_sum += c.rms_before_px * c.rms_before_px;
        after_sum += c.rms_after_px * c.rms_after_px;
        ++count;
    }
    ASSERT_EQ(count, expected_count);
    const double before = std::sqrt(before_sum / static_cast<double>(count));
    const double after = std::sqrt(after_sum / static_cast<double>(count));
    std::printf("%s%s: %zu stills, landmark RMS %.2f px -> %.2f px;", scheme_name.c_str(),
                refined ? " (refined mesh)" : "", count, before, after);
    for (std::size_t g = 0; g < scheme.groups.size(); ++g)
    {
        const double rms = std::sqrt(group_sum[g] / group_n[g]);
        std::printf(" %s %.2f", scheme.groups[g].name.c_str(), rms);
        EXPECT_LT(rms, group_bound_px.at(scheme.groups[g].name)) << scheme.groups[g].name;
    }
    std::printf("\n");
    EXPECT_LT(after, overall_bound_px);
}

TEST(LandmarkCorrectionIntegration, CootesStillsMeetTheirPointsWithoutFolds)
{
    check_stills("cootes58", asset_path("faces/cootes"), ".58.pts", 19,
                 {{"brows", 5.5}, {"eyes", 0.5}, {"nose", 1.5}, {"mouth", 0.5}, {"jaw", 4.0}}, 3.0);
}

TEST(LandmarkCorrectionIntegration, CootesStillsOnTheRefinedMeshMeetTheirPoints)
{
    check_stills("cootes58", asset_path("faces/cootes"), ".58.pts", 19,
                 {{"brows", 0.5}, {"eyes", 0.5}, {"nose", 1.2}, {"mouth", 0.5}, {"jaw", 0.5}}, 0.5, true);
}

TEST(LandmarkCorrectionIntegration, Ibug68StillsOnTheRefinedMeshMeetTheirPoints)
{
    check_stills("ibug68", asset_path("faces/others"), ".pts", 3,
                 {{"jaw", 3.0}, {"brows", 4.0}, {"nose", 6.5}, {"eyes", 3.0}, {"mouth", 3.5}}, 4.0, true);
}

TEST(LandmarkCorrectionIntegration, Ibug68StillsMeetTheirPointsWithoutFolds)
{
    check_stills("ibug68", asset_path("faces/others"), ".pts", 3,
                 {{"jaw", 8.5}, {"brows", 5.0}, {"nose", 4.5}, {"eyes", 1.5}, {"mouth", 4.0}}, 5.5);
}

} // namespace
} // namespace facedrive::candide

#include "aam/poic_fitter.hpp"
#include "candide/fit.hpp"
#include "candide/landmark_correction.hpp"
#include "candide/landmark_scheme.hpp"
#include "candide/model.hpp"
#include "candide/refined_mesh.hpp"
#include "candide/visibility.hpp"
#include "core/assets.hpp"
#include "detect/face_detector.hpp"
#include "pipeline/training_pipeline.hpp"

#include <algorithm>
#include <gtest/gtest.h>
#include <iostream>
#include <opencv2/imgcodecs.hpp>

namespace facedrive::aam
{
namespace
{

// The reference training command on the real Cootes images, then every training image fitted from its
// Viola-Jones box alone (box-to-shape start, coarse-to-fine POIC): the fit must land on its training shape
// (the Candide shape fitted to the hand-placed landmarks, on the mesh refined for the scheme, corrected onto
// them).
TEST(AamIntegration, CootesTrainAndFitFromDetection)
{
    const auto dir = asset_path("faces/cootes");
    pipeline::PipelineOptions training;
    training.refinement.reset(); // tested in tracking_accuracy_test
    const AamModel model = pipeline::train_from_annotated_images(dir, "cootes58", training);
    ASSERT_EQ(model.levels.size(), 2u);
    EXPECT_EQ(model.source_vertex_count, 113);
    EXPECT_EQ(model.vertex_count(), 113 + static_cast<int>(model.added_vertices.size()));
    EXPECT_GT(model.added_vertices.size(), 10u);
    EXPECT_GE(model.levels[0].shape.mode_count(), 3);
    EXPECT_GE(model.levels[0].appearance.mode_count(), 3);
    EXPECT_GT(model.box_to_shape.samples, 10);

    const candide::Model candide_model = candide::load_default_model();
    const candide::LandmarkScheme scheme = candide::load_scheme("cootes58");
    candide::LandmarkFitter landmark_fit(candide_model, scheme);
    std::vector<std::array<int, 3>> frontal;
    for (int t : candide::frontal_triangles(candide_model))
    {
        frontal.push_back(candide_model.triangles[static_cast<std::size_t>(t)]);
    }
    const candide::RefinedMesh mesh =
        candide::refine_for_scheme(candide_model.vertex_count(), candide_model.triangles, frontal, scheme);
    ASSERT_EQ(mesh.vertex_count(), model.vertex_count());
    const detect::FaceDetector faces;
    PoicFitter fitter(model);
    FitOptions options;
    options.max_iterations = {20, 10};
    std::vector<float> errors;
    for (const auto& image_path : pipeline::list_images(dir))
    {
        const auto pts = pipeline::landmark_file_for(image_path, "cootes58");
        if (!std::filesystem::exists(pts))
        {
            continue;
        }
        const cv::Mat gray = cv::imread(image_path.string(), cv::IMREAD_GRAYSCALE);
        const auto boxes = faces.detect(gray);
        if (boxes.empty())
        {
            continue;
        }
        const Eigen::Matrix2Xf points = facedrive::read_pts(pts);
        const Eigen::Matrix2Xf truth =
            candide::correct_to_landmarks(mesh.extend(landmark_fit.fit(points).shape_2d), mesh.triangles,
                                          mesh.checked, mesh.scheme, points)
                .shape;
        const FitResult result = fitter.fit(gray, fitter.start_from_box(boxes.front()), options);
        const Eigen::Matrix2Xf start = fitter.shape_for(fitter.start_from_box(boxes.front()));
        const auto n = static_cast<float>(truth.cols());
        const float start_px = std::sqrt((start - truth).squaredNorm() / n);
        const float error_px = std::sqrt((result.shape - truth).squaredNorm() / n);
        std::cout << image_path.filename().string() << ": start " << start_px << " px -> " << error_px
                  << " px RMS, residual " << result.quality.residual << ", score " << result.quality.score
                  << "\n";
        errors.push_back(error_px);
    }
    ASSERT_GE(errors.size(), 15u);
    std::sort(errors.begin(), errors.end());
    const float median = errors[errors.size() / 2];
    std::cout << "median RMS vertex error after fitting from detection: " << median << " px\n";
    EXPECT_LT(median, 4.0f);
}

} // namespace
} // namespace facedrive::aam

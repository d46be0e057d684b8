// Accuracy on images the model never saw (issue 5): an AAM trained on 13 of Cootes' 19 annotated images
// fits the other 6 from Viola-Jones initialisation; the error of the 13 feature points that the 58-point
// markup also marks (eye corners, brow ends, mouth corners, lip middles, chin; data/track/cootes58_fdp.json)
// is normalised by the outer-eye-corner distance. A contact sheet of the fits is written to
// $TMPDIR/facedrive_track_accuracy.png for people to look at.
#include "aam/model_file.hpp"
#include "candide/fdp_map.hpp"
#include "candide/landmark_scheme.hpp"
#include "candide/model.hpp"
#include "core/assets.hpp"
#include "detect/face_detector.hpp"
#include "pipeline/training_pipeline.hpp"
#include "support/allocation_counter.hpp"
#include "track/aam_fitter.hpp"
#include "track/fdp_accuracy.hpp"
#include "track/landmark_accuracy.hpp"
#include "track/landmark_refinement.hpp"
#include "track/overlay_video.hpp"
#include "track/temp_dir.hpp"

#include <cstdio>
#include <filesystem>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace fs = std::filesystem;
using namespace facedrive;
using namespace facedrive::track;

TEST(TrackingAccuracy, IntegrationUnseenCootesImagesFromViolaJones)
{
    const fs::path cootes = asset_path("faces/cootes");
    std::vector<fs::path> images;
    for (const auto& entry : fs::directory_iterator(cootes))
    {
        if (entry.path().extension() == ".png" &&
            fs::exists(pipeline::landmark_file_for(entry.path(), "cootes58")))
        {
            images.push_back(entry.path());
        }
    }
    std::sort(images.begin(), images.end());
    ASSERT_EQ(images.size(), 19u);

    // Every third image (from the second) is held out; the rest train the model.
    const fs::path train_dir = test_util::fresh_dir("accuracy_train");
    std::vector<fs::path> held_out;
    for (std::size_t i = 0; i < images.size(); ++i)
    {
        if (i % 3 == 1)
        {
            held_out.push_back(images[i]);
            continue;
        }
        const fs::path pts = pipeline::landmark_file_for(images[i], "cootes58");
        fs::create_symlink(images[i], train_dir / images[i].filename());
        fs::create_symlink(pts, train_dir / pts.filename());
    }
    const aam::AamModel model = pipeline::train_from_annotated_images(train_dir, "cootes58", {});

    const auto candide_model = candide::load_default_model();
    const auto fdp = candide::load_default_fdp_map();
    const auto table = load_scheme_fdp_table("cootes58", fdp);
    const detect::FaceDetector detector;
    AamShapeFitter fitter(model);

    const candide::LandmarkScheme scheme58 = candide::load_scheme("cootes58");
    // track --refine's refinement, from the model as trained and as saved and loaded again.
    ASSERT_TRUE(model.refinement) << "train --images --scheme trains the landmark refinement";
    const fs::path saved = train_dir / "model.aam";
    aam::save_model(model, saved);
    const aam::AamModel loaded = aam::load_model(saved);
    LandmarkRefiner refiner(model, candide_model.triangles, "trained");
    LandmarkRefiner refiner_loaded(loaded, candide_model.triangles, saved.string());
    LandmarkErrorSummary all_points, refined_points;
    std::size_t refine_allocations = 0;
    double fit_sum = 0, start_sum = 0;
    std::vector<cv::Mat> tiles;
    for (const auto& image_path : held_out)
    {
        Frame frame;
        frame.bgr = cv::imread(image_path.string());
        cv::cvtColor(frame.bgr, frame.gray_u8, cv::COLOR_BGR2GRAY);
        frame.gray_u8.convertTo(frame.gray_f32, CV_32F);
        const auto boxes = detector.detect(frame.gray_u8);
        ASSERT_FALSE(boxes.empty()) << image_path;
        const auto landmarks = facedrive::read_pts(pipeline::landmark_file_for(image_path, "cootes58"));

        const Eigen::Matrix2Xf start =
            fitter.fitter().shape_for(fitter.fitter().start_from_box(boxes.front()));
        const FitOutcome fit = fitter.fit_from_box(frame.gray_f32, boxes.front());
        ASSERT_TRUE(fit.converged) << image_path;
        const double e_start = fdp_error(start, landmarks, table, fdp).mean;
        const FdpError e = fdp_error(fit.shape, landmarks, table, fdp);
        std::printf("  %s: start %.3f -> fit %.3f (max %.3f, quality %.2f, %d iterations)\n",
                    image_path.filename().c_str(), e_start, e.mean, e.max, fit.quality, fit.iterations);
        EXPECT_LT(e.mean, 0.08) << image_path;
        all_points.add(landmark_error(candide::landmarks_on(fit.shape, scheme58), landmarks, scheme58));
        Eigen::Matrix2Xf refined = fit.shape, refined_again = fit.shape;
        EXPECT_TRUE(refiner.refine(frame.gray_f32, refined)) << image_path << ": the refined mesh folds";
        (void)refiner_loaded.refine(frame.gray_f32, refined_again);
        EXPECT_EQ(refined, refined_again) << "the saved and loaded refinement must give the same shape";
        refined_points.add(landmark_error(candide::landmarks_on(refined, scheme58), landmarks, scheme58));
        if (facedrive::testing::allocation_counting_available())
        {
            refined_again = fit.shape;
            facedrive::testing::AllocationCounter counter;
            (void)refiner_loaded.refine(frame.gray_f32, refined_again);
            refine_allocations += counter.count();
        }
        fit_sum += e.mean;
        start_sum += e_start;

        TrackedFrame tracked;
        tracked.status = FrameStatus::Redetected;
        tracked.quality = fit.quality;
        tracked.shape = fit.shape;
        frame.index = static_cast<int>(tiles.size());
        draw_tracking_overlay(frame.bgr, candide_model, frame, tracked);
        for (Eigen::Index i = 0; i < landmarks.cols(); ++i)
        {
            cv::circle(frame.bgr, {static_cast<int>(landmarks(0, i)), static_cast<int>(landmarks(1, i))}, 2,
                       cv::Scalar(255, 0, 255), cv::FILLED);
        }
        cv::Mat tile;
        cv::resize(frame.bgr, tile, {320, 240}, 0, 0, cv::INTER_AREA);
        tiles.push_back(tile);
    }
    const double mean_fit = fit_sum / static_cast<double>(held_out.size());
    const double mean_start = start_sum / static_cast<double>(held_out.size());
    std::printf("mean FDP error over %zu unseen images (outer-eye distance): start %.4f, fit %.4f\n",
                held_out.size(), mean_start, mean_fit);
    // Measured 0.028 with corrected training shapes (0.035 with the least-squares Candide fits; the
    // least-squares fit straight to the markup gives 0.032); the bound leaves margin for other settings.
    EXPECT_LT(mean_fit, 0.06);
    EXPECT_LT(mean_fit, 0.8 * mean_start) << "the fit must improve on the detection's initial shape";
    // All 58 annotated points through the landmark map (bench_landmark_accuracy's measure): measured 0.025
    // with corrected training shapes (bench_landmark_accuracy, leave-4-out: 0.026; least-squares shapes
    // 0.032).
    const LandmarkErrorSummary points = all_points.averaged();
    std::printf("mean error of all 58 points (outer-eye distance): %.4f\n", points.mean);
    EXPECT_LT(points.mean, 0.035);
    // track --refine on the same fits (the refined Candide-3 vertices read through the same map): measured
    // 0.0306 -> 0.0269 (x0.879; a still whose whole move would fold a triangle takes half or a quarter of
    // it). It must lower the error by at least 7%.
    const LandmarkErrorSummary refined_mean = refined_points.averaged();
    std::printf("with the landmark refinement: %.4f\n", refined_mean.mean);
    EXPECT_LT(refined_mean.mean, 0.93 * points.mean);
    EXPECT_EQ(refine_allocations, 0u) << "track --refine must not allocate per frame";

    cv::Mat top, bottom, sheet;
    cv::hconcat(std::vector<cv::Mat>(tiles.begin(), tiles.begin() + 3), top);
    cv::hconcat(std::vector<cv::Mat>(tiles.begin() + 3, tiles.begin() + 6), bottom);
    cv::vconcat(top, bottom, sheet);
    cv::imwrite((fs::temp_directory_path() / "facedrive_track_accuracy.png").string(), sheet);
}

// Landmark accuracy side by side (issue 15): leave-k-out over Cootes' 19 annotated stills. Each fold trains
// on the other stills and fits the held-out ones from their Viola-Jones box:
//   - facedrive: `train --images --scheme cootes58` (training shapes on the AAM mesh refined for the
//     scheme, corrected onto their points), then the tracker's fit from a detection
//     (track::AamShapeFitter::fit_from_box); the 58 points read off the fitted refined mesh through
//     data/landmarks/cootes58_to_candide.json as refined (candide/refined_mesh.hpp);
//   - facedrive with the least-squares Candide shapes as they were before the correction;
//   - POIC and SIC+Huber followed by the landmark refinement (aam/landmark_regressor.hpp) trained on the
//     fold's training stills only: the fitted mesh's landmarks refined, the mesh corrected onto them with
//     the training shapes' solve (candide/landmark_correction.hpp), the 58 points read back off it; and
//     the refined landmarks themselves after each stage;
//   - OpenCV's cv::face::FacemarkAAM (Fast-SIC) trained on the same stills' 58 points, started from the
//     same box through the same box-to-shape relation;
//   - dlib's generic 68-point predictor on the same box, carried to the 58 points through a Candide fit
//     (ibug68 scheme, corrected) and the cootes58 map.
// Error: mean point distance / outer-eye-corner distance of the markup, per point group and overall. Also
// prints the fitting floor (the Candide fit, and the corrected shape, against each still's own points) and,
// with --diagnose, the held-out still's corrected shape projected onto the fold's shape model and POIC
// started from it.
// Training follows `train`'s defaults; --width, --shape-variance, --max-shape-modes, --appearance-variance,
// --levels, --animation-delta, --shape-delta (pipeline/unit_augmentation.hpp) and --no-unit-augmentation
// change them. --in-sample trains on every still and fits the same stills: the error with no
// generalisation asked of the model, beside the held-out one.
//   bench_landmark_accuracy [--k K] [--overlay DIR] [--no-peers] [--width PX] [--shape-variance V]
//                           [--max-shape-modes N] [--appearance-variance V] [--levels N] [--animation-delta
//                           D]
//                           [--shape-delta D] [--no-unit-augmentation] [--in-sample] [--diagnose]
//                           [--sdm-stages N] [--sdm-ridge R] [--sdm-starts N] [--sdm-blend B]
//                           [--sdm-window FIRST LAST]
// The --sdm-* flags change the refinement's training (aam::LandmarkRegressorOptions).
#include "aam/landmark_regressor.hpp"
#include "candide/fit.hpp"
#include "candide/landmark_correction.hpp"
#include "candide/overlay.hpp"
#include "candide/refined_mesh.hpp"
#include "candide/visibility.hpp"
#include "core/assets.hpp"
#include "core/pts_file.hpp"
#include "detect/face_detector.hpp"
#include "detect/landmark_detector.hpp"
#include "pipeline/training_pipeline.hpp"
#include "track/aam_fitter.hpp"
#include "track/landmark_accuracy.hpp"
#include "track/landmark_refinement.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <opencv2/face.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

namespace
{
namespace fs = std::filesystem;
using namespace facedrive;
using Clock = std::chrono::steady_clock;

struct Still
{
    fs::path image;
    cv::Mat bgr, gray_u8, gray_f32;
    Eigen::Matrix2Xf points; // 2 x 58
    cv::Rect box;            // Viola-Jones box holding the points' centre
};

std::vector<Still> load_stills()
{
    const fs::path dir = asset_path("faces/cootes");
    const detect::FaceDetector detector;
    std::vector<Still> out;
    for (const fs::path& image : pipeline::list_images(dir))
    {
        const fs::path pts = pipeline::landmark_file_for(image, "cootes58");
        if (!fs::exists(pts))
        {
            continue;
        }
        Still s;
        s.image = image;
        s.bgr = cv::imread(image.string());
        cv::cvtColor(s.bgr, s.gray_u8, cv::COLOR_BGR2GRAY);
        s.gray_u8.convertTo(s.gray_f32, CV_32F);
        s.points = read_pts(pts);
        const Eigen::Vector2f c = s.points.rowwise().mean();
        for (const cv::Rect& box : detector.detect(s.gray_u8))
        {
            if (box.contains(cv::Point(static_cast<int>(c.x()), static_cast<int>(c.y()))))
            {
                s.box = box;
                break;
            }
        }
        out.push_back(std::move(s));
    }
    return out;
}

double median(std::vector<double> v)
{
    std::sort(v.begin(), v.end());
    return v.empty() ? 0 : v[v.size() / 2];
}

struct MethodResult
{
    track::LandmarkErrorSummary errors;
    std::vector<double> fit_ms;
    int missed = 0; // held-out stills without a result (no box, diverged)
};

std::vector<cv::Point2f> to_points(const Eigen::Matrix2Xf& m)
{
    std::vector<cv::Point2f> out;
    for (Eigen::Index i = 0; i < m.cols(); ++i)
    {
        out.emplace_back(m(0, i), m(1, i));
    }
    return out;
}

Eigen::Matrix2Xf from_points(const std::vector<cv::Point2f>& p)
{
    Eigen::Matrix2Xf out(2, static_cast<Eigen::Index>(p.size()));
    for (std::size_t i = 0; i < p.size(); ++i)
    {
        out.col(static_cast<Eigen::Index>(i)) = Eigen::Vector2f(p[i].x, p[i].y);
    }
    return out;
}

// FacemarkAAM with the box-to-shape relation learnt from the same training stills (mean centroid offset
// and size ratio of the markup to the Viola-Jones box), so that it starts where facedrive starts.
struct FacemarkPeer
{
    cv::Ptr<cv::face::FacemarkAAM> facemark;
    float scale_per_box = 0, offset_x = 0, offset_y = 0;

    FacemarkPeer(const std::vector<const Still*>& train)
    {
        cv::face::FacemarkAAM::Params params;
        params.verbose = false;
        params.save_model = false;
        params.scales = {1.0f};
        facemark = cv::face::FacemarkAAM::create(params);
        for (const Still* s : train)
        {
            facemark->addTrainingSample(s->gray_u8, to_points(s->points));
        }
        facemark->training();
        cv::face::FacemarkAAM::Data data;
        facemark->getData(&data);
        const Eigen::Matrix2Xf s0 = from_points(data.s0);
        const float s0_size = std::sqrt((s0.colwise() - s0.rowwise().mean()).squaredNorm());
        int used = 0;
        for (const Still* s : train)
        {
            if (s->box.empty())
            {
                continue;
            }
            const Eigen::Vector2f c = s->points.rowwise().mean();
            const float size = std::sqrt((s->points.colwise() - c).squaredNorm());
            const float w = static_cast<float>(s->box.width);
            scale_per_box += size / s0_size / w;
            offset_x += (c.x() - (s->box.x + 0.5f * w)) / w;
            offset_y += (c.y() - (s->box.y + 0.5f * s->box.height)) / w;
            ++used;
        }
        scale_per_box /= static_cast<float>(std::max(1, used));
        offset_x /= static_cast<float>(std::max(1, used));
        offset_y /= static_cast<float>(std::max(1, used));
    }

    Eigen::Matrix2Xf fit(const Still& s) const
    {
        const float w = static_cast<float>(s.box.width);
        cv::face::FacemarkAAM::Config config(
            cv::Mat::eye(2, 2, CV_32F),
            {s.box.x + 0.5f * w + offset_x * w, s.box.y + 0.5f * s.box.height + offset_y * w},
            scale_per_box * w);
        // A vector of Mats: OpenCV 4.6 resizes a vector<vector<Point2f>> output to 68 points and drops the
        // fitted ones for any other point count; a Mat is reassigned whole.
        std::vector<cv::Mat> landmarks;
        facemark->fitConfig(s.gray_u8, std::vector<cv::Rect>{s.box}, landmarks, {config});
        const cv::Mat points = landmarks.front().reshape(2, static_cast<int>(landmarks.front().total()));
        return from_points(std::vector<cv::Point2f>(points.begin<cv::Point2f>(), points.end<cv::Point2f>()));
    }
};

struct Variant
{
    std::string name;
    std::unique_ptr<track::AamShapeFitter> fitter;
    cv::Scalar colour;
};

track::AamFitterOptions with_fitter(std::string_view name, int starts = 1)
{
    track::AamFitterOptions o;
    o.set_algorithm(name);
    o.detection_starts = starts;
    return o;
}

// The facedrive rows: the corrected model with each fitter, and the least-squares model with POIC.
std::vector<Variant> facedrive_variants(const aam::AamModel& corrected, const aam::AamModel& lsq)
{
    std::vector<Variant> v;
    v.push_back({"facedrive POIC (corrected shapes)",
                 std::make_unique<track::AamShapeFitter>(corrected),
                 {0, 0, 255}});
    v.push_back({"facedrive SIC (corrected shapes)",
                 std::make_unique<track::AamShapeFitter>(corrected, with_fitter("sic")),
                 {0, 128, 255}});
    v.push_back({"facedrive SIC+Huber (corrected shapes)",
                 std::make_unique<track::AamShapeFitter>(corrected, with_fitter("sic-huber")),
                 {0, 200, 255}});
    v.push_back(
        {"facedrive POIC (least-squares shapes)", std::make_unique<track::AamShapeFitter>(lsq), {255, 0, 0}});
    v.push_back({"facedrive POIC, 9 starts (corrected shapes)",
                 std::make_unique<track::AamShapeFitter>(corrected, with_fitter("poic", 9)),
                 {128, 0, 255}});
    return v;
}

void print_row(const char* name, const track::LandmarkErrorSummary& e, double ms, int missed)
{
    std::printf("%-44s", name);
    for (double g : e.per_group)
    {
        std::printf(" %6.2f%%", 100 * g);
    }
    std::printf("  %7.3f%%", 100 * e.mean);
    if (ms > 0)
    {
        std::printf("  %8.2f ms", ms);
    }
    if (missed > 0)
    {
        std::printf("  (%d missed)", missed);
    }
    std::printf("\n");
}

// The training shape before (least-squares Candide fit) and after the correction, side by side, cropped to
// the face and enlarged: wireframe, markup (green) and the scheme's points on the mesh (red).
// The same for a held-out still's fit before and after the refinement: other labels and file prefix.
void write_before_after(const fs::path& dir, const Still& s, const candide::Model& model,
                        const candide::LandmarkScheme& scheme, const Eigen::Matrix2Xf& before,
                        const Eigen::Matrix2Xf& after,
                        const std::array<const char*, 3>& labels = {"least-squares Candide fit", "corrected",
                                                                    "training_"})
{
    const Eigen::Vector2f lo = s.points.rowwise().minCoeff(), hi = s.points.rowwise().maxCoeff();
    const cv::Rect face = cv::Rect(cv::Point(static_cast<int>(lo.x()) - 20, static_cast<int>(lo.y()) - 40),
                                   cv::Point(static_cast<int>(hi.x()) + 20, static_cast<int>(hi.y()) + 20)) &
                          cv::Rect(0, 0, s.bgr.cols, s.bgr.rows);
    std::vector<cv::Mat> panels;
    for (const Eigen::Matrix2Xf* shape : {&before, &after})
    {
        cv::Mat big;
        cv::resize(s.bgr(face), big, {}, 2.0, 2.0, cv::INTER_CUBIC);
        const Eigen::Matrix2Xf moved = 2.0f * (shape->colwise() - Eigen::Vector2f(face.x, face.y));
        const Eigen::Matrix2Xf marks = 2.0f * (s.points.colwise() - Eigen::Vector2f(face.x, face.y));
        candide::draw_fit_overlay(big, model, moved, scheme, marks);
        cv::putText(big, shape == &before ? labels[0] : labels[1], {8, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.7,
                    {255, 255, 255}, 2, cv::LINE_AA);
        panels.push_back(big);
    }
    cv::Mat sheet;
    cv::hconcat(panels, sheet);
    fs::create_directories(dir);
    cv::imwrite((dir / (labels[2] + s.image.stem().string() + ".png")).string(), sheet);
}

void draw_points(cv::Mat& image, const Eigen::Matrix2Xf& p, const cv::Scalar& colour)
{
    for (Eigen::Index i = 0; i < p.cols(); ++i)
    {
        if (p.col(i).allFinite())
        {
            cv::circle(image,
                       {static_cast<int>(std::lround(p(0, i))), static_cast<int>(std::lround(p(1, i)))}, 2,
                       colour, cv::FILLED, cv::LINE_AA);
        }
    }
}

} // namespace

int main(int argc, char** argv)
{
    int k = 4;
    fs::path overlay_dir;
    bool peers = true;
    bool diagnose = false;
    bool in_sample = false; // --in-sample: train on every still and fit the same stills (no held-out)
    pipeline::PipelineOptions training; // `train` defaults unless the flags below change them
    aam::LandmarkRegressorOptions sdm_options;
    for (int i = 1; i < argc; ++i)
    {
        if (std::strcmp(argv[i], "--k") == 0 && i + 1 < argc)
        {
            k = std::max(1, std::atoi(argv[++i]));
        }
        else if (std::strcmp(argv[i], "--overlay") == 0 && i + 1 < argc)
        {
            overlay_dir = argv[++i];
        }
        else if (std::strcmp(argv[i], "--width") == 0 && i + 1 < argc)
        {
            training.training.shape.mean_width_px = static_cast<float>(std::atof(argv[++i]));
        }
        else if (std::strcmp(argv[i], "--shape-variance") == 0 && i + 1 < argc)
        {
            training.training.shape.retained_variance = std::atof(argv[++i]);
        }
        else if (std::strcmp(argv[i], "--appearance-variance") == 0 && i + 1 < argc)
        {
            training.training.appearance.retained_variance = std::atof(argv[++i]);
        }
        else if (std::strcmp(argv[i], "--levels") == 0 && i + 1 < argc)
        {
            training.training.levels = std::atoi(argv[++i]);
        }
        else if (std::strcmp(argv[i], "--animation-delta") == 0 && i + 1 < argc && training.unit_augmentation)
        {
            training.unit_augmentation->animation_delta = std::atof(argv[++i]);
        }
        else if (std::strcmp(argv[i], "--shape-delta") == 0 && i + 1 < argc && training.unit_augmentation)
        {
            training.unit_augmentation->shape_delta = std::atof(argv[++i]);
        }
        else if (std::strcmp(argv[i], "--no-unit-augmentation") == 0)
        {
            training.unit_augmentation.reset();
        }
        else if (std::strcmp(argv[i], "--max-shape-modes") == 0 && i + 1 < argc)
        {
            training.training.shape.max_modes = std::atoi(argv[++i]);
        }
        else if (std::strcmp(argv[i], "--sdm-stages") == 0 && i + 1 < argc)
        {
            sdm_options.stages = std::atoi(argv[++i]);
        }
        else if (std::strcmp(argv[i], "--sdm-ridge") == 0 && i + 1 < argc)
        {
            sdm_options.ridge = static_cast<float>(std::atof(argv[++i]));
        }
        else if (std::strcmp(argv[i], "--sdm-starts") == 0 && i + 1 < argc)
        {
            sdm_options.starts_per_image = std::atoi(argv[++i]);
        }
        else if (std::strcmp(argv[i], "--sdm-blend") == 0 && i + 1 < argc)
        {
            sdm_options.blend_max = static_cast<float>(std::atof(argv[++i]));
        }
        else if (std::strcmp(argv[i], "--sdm-window") == 0 && i + 2 < argc)
        {
            sdm_options.first_window = static_cast<float>(std::atof(argv[++i]));
            sdm_options.last_window = static_cast<float>(std::atof(argv[++i]));
        }
        else if (std::strcmp(argv[i], "--diagnose") == 0)
        {
            diagnose = true;
        }
        else if (std::strcmp(argv[i], "--in-sample") == 0)
        {
            in_sample = true;
        }
        else if (std::strcmp(argv[i], "--no-peers") == 0)
        {
            peers = false;
        }
        else
        {
            std::fprintf(stderr,
                         "usage: bench_landmark_accuracy [--k K] [--overlay DIR] [--no-peers] [--width PX] "
                         "[--shape-variance V] [--max-shape-modes N] [--appearance-variance V] [--levels N] "
                         "[--animation-delta D] [--shape-delta D] [--no-unit-augmentation] [--in-sample] "
                         "[--diagnose] [--sdm-stages N] [--sdm-ridge R] [--sdm-starts N] [--sdm-blend B] "
                         "[--sdm-window FIRST LAST]\n");
            return 2;
        }
    }
    const std::vector<Still> stills = load_stills();
    const candide::LandmarkScheme cootes = candide::load_scheme("cootes58");
    const candide::LandmarkScheme ibug = candide::load_scheme("ibug68");
    const candide::Model candide_model = candide::load_default_model();
    std::vector<std::array<int, 3>> frontal;
    for (int t : candide::frontal_triangles(candide_model))
    {
        frontal.push_back(candide_model.triangles[static_cast<std::size_t>(t)]);
    }
    // The AAM mesh `train` builds for the scheme, and Candide-3 with its vertices for the overlays.
    const candide::RefinedMesh refined =
        candide::refine_for_scheme(candide_model.vertex_count(), candide_model.triangles, frontal, cootes);
    candide::Model refined_model = candide::extend_model(candide_model, refined.added);
    refined_model.triangles = refined.triangles;
    std::fprintf(stderr, "AAM mesh: %d vertices (%zu added on edges), %zu frontal triangles\n",
                 refined.vertex_count(), refined.added.size(), refined.checked.size());
    const int folds = in_sample ? 1
                                : static_cast<int>((stills.size() + static_cast<std::size_t>(k) - 1) /
                                                   static_cast<std::size_t>(k));
    std::fprintf(stderr, "%zu stills, leave-%d-out: %d folds\n", stills.size(), k, folds);

    // The fitting floor: training shapes against their own points.
    MethodResult floor_lsq, floor_corrected;
    {
        candide::LandmarkFitter fitter(candide_model, cootes);
        double rms_lsq = 0, rms_corrected = 0;
        int folded = 0;
        for (const Still& s : stills)
        {
            const candide::FitResult fit = fitter.fit(s.points);
            const Eigen::Matrix2Xf extended = refined.extend(fit.shape_2d);
            const candide::LandmarkCorrection c = candide::correct_to_landmarks(
                extended, refined.triangles, refined.checked, refined.scheme, s.points);
            floor_lsq.errors.add(
                track::landmark_error(candide::landmarks_on(fit.shape_2d, cootes), s.points, cootes));
            floor_corrected.errors.add(
                track::landmark_error(candide::landmarks_on(c.shape, refined.scheme), s.points, cootes));
            if (!overlay_dir.empty())
            {
                write_before_after(overlay_dir, s, refined_model, refined.scheme, extended, c.shape);
            }
            if (diagnose)
            {
                const Eigen::Matrix2Xf on = candide::landmarks_on(c.shape, refined.scheme);
                Eigen::Index worst = 0;
                ((on - s.points).colwise().norm()).maxCoeff(&worst);
                std::fprintf(stderr,
                             "  %s: corrected %.3f px RMS, %d stiffening rounds, %d folded, worst landmark "
                             "%d %.2f px\n",
                             s.image.filename().c_str(), c.rms_after_px, c.fold_rounds, c.folded_triangles,
                             static_cast<int>(worst), (on.col(worst) - s.points.col(worst)).norm());
            }
            if (diagnose)
            {
                for (const auto& t : refined.checked)
                {
                    const auto area = [&](const Eigen::Matrix2Xf& m)
                    {
                        const Eigen::Vector2f u = m.col(t[1]) - m.col(t[0]), w = m.col(t[2]) - m.col(t[0]);
                        return u.x() * w.y() - u.y() * w.x();
                    };
                    if (area(extended) * area(c.shape) <= 0 && std::abs(area(extended)) > 1e-6f)
                    {
                        std::fprintf(stderr, "    folded %d %d %d\n", t[0], t[1], t[2]);
                    }
                }
            }
            const double lsq_rms = candide::landmark_rms_px(fit.shape_2d, cootes, s.points);
            rms_lsq += lsq_rms * lsq_rms;
            rms_corrected += c.rms_after_px * c.rms_after_px;
            folded += c.folded_triangles;
        }
        std::printf(
            "floor over %zu stills: Candide least-squares fit %.2f px RMS, corrected %.3f px RMS, %d folded "
            "triangles\n",
            stills.size(), std::sqrt(rms_lsq / static_cast<double>(stills.size())),
            std::sqrt(rms_corrected / static_cast<double>(stills.size())), folded);
    }

    std::map<std::string, MethodResult> results;
    std::vector<double> refine_ms; // the refinement alone, per held-out still
    int mesh_folds = 0;            // folded triangles left by the correction onto refined landmarks
    std::vector<double> track_ms_320, refine_ms_320; // a POIC tracking step and the refinement at 320x240
    std::vector<double> track_refine_ms_320;         // track --refine's step (refinement + mapping)
    std::vector<double> track_refine_2_ms_320;       // the same with --refine-stages 2
    std::size_t track_refiner_partial = 0, track_refiner_rejected = 0, track_refiner_total = 0;
    const detect::LandmarkDetector dlib_predictor;
    candide::LandmarkFitter ibug_fitter(candide_model, ibug);
    candide::LandmarkFitter diagnose_fitter(candide_model, cootes);
    const fs::path work = fs::temp_directory_path() / "facedrive_landmark_accuracy";
    std::vector<cv::Mat> tiles;
    for (int f = 0; f < folds; ++f)
    {
        std::vector<const Still*> train, test;
        for (std::size_t i = 0; i < stills.size(); ++i)
        {
            const bool held_out = static_cast<int>(i) % folds == f;
            if (held_out || in_sample)
            {
                test.push_back(&stills[i]);
            }
            if (!held_out || in_sample)
            {
                train.push_back(&stills[i]);
            }
        }
        std::fprintf(stderr, "fold %d/%d: training on %zu, testing %zu\n", f + 1, folds, train.size(),
                     test.size());
        fs::remove_all(work);
        fs::create_directories(work);
        for (const Still* s : train)
        {
            const fs::path pts = pipeline::landmark_file_for(s->image, "cootes58");
            fs::create_symlink(s->image, work / s->image.filename());
            fs::create_symlink(pts, work / pts.filename());
        }
        pipeline::PipelineOptions corrected_options = training;
        pipeline::PipelineOptions lsq_options = training;
        lsq_options.correct_shapes = false;
        lsq_options.refinement.reset();
        // The landmark refinement after the fit (aam/landmark_regressor.hpp), trained by `train` on this
        // fold's training stills only: their markup where the scheme maps it.
        corrected_options.refinement = sdm_options;
        const auto t_train = Clock::now();
        const aam::AamModel corrected =
            pipeline::train_from_annotated_images(work, "cootes58", corrected_options);
        std::fprintf(stderr, "  model with refinement trained in %.1f s\n",
                     std::chrono::duration<double>(Clock::now() - t_train).count());
        const aam::AamModel lsq = pipeline::train_from_annotated_images(work, "cootes58", lsq_options);
        std::unique_ptr<FacemarkPeer> facemark;
        if (peers)
        {
            facemark = std::make_unique<FacemarkPeer>(train);
        }
        std::vector<Variant> variants = facedrive_variants(corrected, lsq);
        aam::LandmarkRegressor regressor = corrected.refinement->regressor;
        // `track --refine`'s path: the refinement mapped onto the 113 Candide-3 vertices the tracker hands
        // on.
        track::LandmarkRefiner track_refiner(corrected, candide_model.triangles, "fold model");
        track::LandmarkRefiner track_refiner_2(corrected, candide_model.triangles, "fold model");
        track_refiner_2.set_stage_count(2); // track --refine --refine-stages 2

        for (const Still* s : test)
        {
            cv::Mat overlay = s->bgr.clone();
            draw_points(overlay, s->points, {0, 255, 0});
            const auto run = [&](const std::string& name, auto&& fit_fn, const cv::Scalar& colour)
            {
                MethodResult& r = results[name];
                if (s->box.empty())
                {
                    ++r.missed;
                    return;
                }
                const auto t0 = Clock::now();
                const Eigen::Matrix2Xf predicted = fit_fn();
                r.fit_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
                r.errors.add(track::landmark_error(predicted, s->points, cootes));
                draw_points(overlay, predicted, colour);
            };
            for (Variant& v : variants)
            {
                run(
                    v.name,
                    [&]
                    {
                        (void)v.fitter->fit_from_box(s->gray_f32, s->box);
                        return candide::landmarks_on(v.fitter->full_shape(), refined.scheme);
                    },
                    v.colour);
            }
            // What `track` hands on: POIC's Candide-3 vertices (the added ones back on their edges), as
            // fitted or after track --refine (refiner null: as fitted).
            const auto candide_vertices = [&](track::LandmarkRefiner* refiner)
            {
                (void)variants[0].fitter->fit_from_box(s->gray_f32, s->box);
                Eigen::Matrix2Xf shape =
                    variants[0].fitter->full_shape().leftCols(corrected.source_vertex_count);
                if (refiner)
                {
                    (void)refiner->refine(s->gray_f32, shape);
                }
                return candide::landmarks_on(refined.extend(shape), refined.scheme);
            };
            run("POIC (Candide-3 vertices, as track hands on)", [&] { return candide_vertices(nullptr); },
                {255, 128, 0});
            run("POIC + track --refine (Candide-3 vertices)",
                [&]
                {
                    const std::size_t partial = track_refiner.partial_frames();
                    const std::size_t rejected = track_refiner.rejected_frames();
                    const Eigen::Matrix2Xf marks = candide_vertices(&track_refiner);
                    track_refiner_partial += track_refiner.partial_frames() - partial;
                    track_refiner_rejected += track_refiner.rejected_frames() - rejected;
                    ++track_refiner_total;
                    return marks;
                },
                {255, 128, 0});
            run("POIC + track --refine --refine-stages 2 (Candide-3 vertices)",
                [&] { return candide_vertices(&track_refiner_2); }, {255, 128, 0});
            // The refinement after POIC and after SIC+Huber: the fitted mesh's landmarks moved by the
            // regressor, then the mesh corrected onto them (the training shapes' solve), read back.
            for (std::size_t vi : {std::size_t{0}, std::size_t{2}})
            {
                Variant& v = variants[vi];
                Eigen::Matrix2Xf before_refinement, refined_mesh_shape;
                run(v.name + " + refinement",
                    [&]
                    {
                        (void)v.fitter->fit_from_box(s->gray_f32, s->box);
                        Eigen::Matrix2Xf marks =
                            candide::landmarks_on(v.fitter->full_shape(), refined.scheme);
                        before_refinement = marks;
                        const auto t0 = Clock::now();
                        regressor.refine(s->gray_f32, marks);
                        refine_ms.push_back(
                            std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
                        const candide::LandmarkCorrection c =
                            candide::correct_to_landmarks(v.fitter->full_shape(), refined.triangles,
                                                          refined.checked, refined.scheme, marks);
                        mesh_folds += c.folded_triangles;
                        refined_mesh_shape = c.shape;
                        return candide::landmarks_on(c.shape, refined.scheme);
                    },
                    {0, 255, 128});
                if (!overlay_dir.empty() && !s->box.empty() && vi == 0)
                {
                    write_before_after(overlay_dir, *s, refined_model, refined.scheme, v.fitter->full_shape(),
                                       refined_mesh_shape,
                                       {"POIC fit (held out)", "after refinement", "refinement_"});
                }
                if (!s->box.empty() && vi == 0)
                {
                    // Per-frame cost at 320x240, side by side in this process: a POIC tracking step from
                    // the fitted shape (halved) and the refinement of its landmarks, 5 runs each.
                    cv::Mat half;
                    cv::resize(s->gray_f32, half, {320, 240}, 0, 0, cv::INTER_AREA);
                    const Eigen::Matrix2Xf start = 0.5f * v.fitter->full_shape();
                    const Eigen::Matrix2Xf half_marks = 0.5f * before_refinement;
                    track::FitOutcome outcome;
                    Eigen::Matrix2Xf marks = half_marks, candide_shape;
                    regressor.refine(half, marks);
                    v.fitter->fit_from_shape(half, start, outcome);
                    for (int rep = 0; rep < 5; ++rep)
                    {
                        const auto t0 = Clock::now();
                        v.fitter->fit_from_shape(half, start, outcome);
                        const auto t1 = Clock::now();
                        marks = half_marks;
                        regressor.refine(half, marks);
                        const auto t2 = Clock::now();
                        candide_shape = outcome.shape;
                        (void)track_refiner.refine(half, candide_shape);
                        const auto t3 = Clock::now();
                        candide_shape = outcome.shape;
                        (void)track_refiner_2.refine(half, candide_shape);
                        track_refine_2_ms_320.push_back(
                            std::chrono::duration<double, std::milli>(Clock::now() - t3).count());
                        track_ms_320.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
                        refine_ms_320.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
                        track_refine_ms_320.push_back(
                            std::chrono::duration<double, std::milli>(t3 - t2).count());
                    }
                }
                if (!s->box.empty())
                {
                    // Each stage's own contribution, POIC only.
                    for (int stages = 1; vi == 0 && stages <= static_cast<int>(regressor.stages().size());
                         ++stages)
                    {
                        Eigen::Matrix2Xf marks = before_refinement;
                        regressor.refine(s->gray_f32, marks, stages);
                        results["  refinement, first " + std::to_string(stages) + " stage(s), landmarks"]
                            .errors.add(track::landmark_error(marks, s->points, cootes));
                    }
                }
            }
            if (diagnose)
            {
                // Where the error comes from: the held-out still's own corrected shape as the shape model
                // sees it (projection onto s0 + S p), and POIC started there instead of at the detection.
                const candide::FitResult own = diagnose_fitter.fit(s->points);
                const Eigen::Matrix2Xf truth =
                    candide::correct_to_landmarks(refined.extend(own.shape_2d), refined.triangles,
                                                  refined.checked, refined.scheme, s->points)
                        .shape;
                track::AamShapeFitter& poic = *variants.front().fitter;
                run("diagnosis: shape model projection",
                    [&] {
                        return candide::landmarks_on(poic.fitter().shape_for(poic.fitter().params_for(truth)),
                                                     refined.scheme);
                    },
                    {255, 255, 255});
                run("diagnosis: POIC from the true shape",
                    [&]
                    {
                        (void)poic.fit_from_shape(s->gray_f32, truth);
                        return candide::landmarks_on(poic.full_shape(), refined.scheme);
                    },
                    {255, 255, 0});
            }
            if (peers)
            {
                run("OpenCV FacemarkAAM (same stills)", [&] { return facemark->fit(*s); }, {0, 255, 255});
                run("dlib 68 (generic) via Candide + map",
                    [&]
                    {
                        const Eigen::Matrix2Xf p68 = dlib_predictor.landmarks(s->gray_u8, s->box);
                        const candide::FitResult fit = ibug_fitter.fit(p68);
                        const auto c = candide::correct_to_landmarks(fit.shape_2d, candide_model.triangles,
                                                                     frontal, ibug, p68);
                        return candide::landmarks_on(c.shape, cootes);
                    },
                    {255, 0, 255});
            }
            if (!overlay_dir.empty())
            {
                cv::putText(overlay, s->image.filename().string(), {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.6,
                            {255, 255, 255}, 1, cv::LINE_AA);
                tiles.push_back(overlay);
            }
        }
    }

    std::printf("\nheld-out error / outer-eye-corner distance (leave-%d-out, %zu stills)\n", k,
                stills.size());
    std::printf("%-44s", "method");
    for (const auto& g : cootes.groups)
    {
        std::printf(" %7s", g.name.c_str());
    }
    std::printf("  %8s  %11s\n", "overall", "fit (median)");
    for (const auto& [name, r] : results)
    {
        print_row(name.c_str(), r.errors.averaged(), median(r.fit_ms), r.missed);
    }
    std::printf("refinement alone: %.3f ms median per still (%zu stills); %d folded triangles after the "
                "correction onto refined landmarks\n",
                median(refine_ms), refine_ms.size(), mesh_folds);
    std::printf("at 320x240, median of %zu: POIC tracking step %.3f ms, refinement %.3f ms (ratio %.2f)\n",
                refine_ms_320.size(), median(track_ms_320), median(refine_ms_320),
                median(refine_ms_320) / std::max(1e-9, median(track_ms_320)));
    std::printf("at 320x240, median of %zu: track --refine's refinement + mapping %.3f ms (ratio %.2f to the "
                "POIC step); %zu of %zu held-out stills took a partial move, %zu none\n",
                track_refine_ms_320.size(), median(track_refine_ms_320),
                median(track_refine_ms_320) / std::max(1e-9, median(track_ms_320)), track_refiner_partial,
                track_refiner_total, track_refiner_rejected);
    std::printf(
        "at 320x240, median of %zu: track --refine --refine-stages 2 %.3f ms (ratio %.2f to the POIC step)\n",
        track_refine_2_ms_320.size(), median(track_refine_2_ms_320),
        median(track_refine_2_ms_320) / std::max(1e-9, median(track_ms_320)));
    print_row("floor: Candide least-squares fit", floor_lsq.errors.averaged(), 0, 0);
    print_row("floor: corrected training shapes", floor_corrected.errors.averaged(), 0, 0);

    if (!overlay_dir.empty())
    {
        fs::create_directories(overlay_dir);
        for (std::size_t i = 0; i < tiles.size(); ++i)
        {
            cv::Mat small;
            cv::resize(tiles[i], small, {480, 360}, 0, 0, cv::INTER_AREA);
            cv::imwrite((overlay_dir / ("heldout_" + std::to_string(i) + ".png")).string(), small);
        }
        std::fprintf(stderr,
                     "overlays in %s (green: markup, red: facedrive, blue: least-squares model, yellow: "
                     "FacemarkAAM, magenta: dlib)\n",
                     overlay_dir.c_str());
    }
    return 0;
}

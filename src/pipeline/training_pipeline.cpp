#include "pipeline/training_pipeline.hpp"

#include "aam/frame_selection.hpp"
#include "candide/fit.hpp"
#include "candide/landmark_correction.hpp"
#include "candide/landmark_scheme.hpp"
#include "candide/model.hpp"
#include "candide/refined_mesh.hpp"
#include "candide/visibility.hpp"
#include "core/error.hpp"
#include "detect/face_detector.hpp"
#include "detect/landmark_detector.hpp"
#include "pipeline/pose_augmentation.hpp"
#include "pipeline/turned_views.hpp"
#include "pipeline/unit_augmentation.hpp"
#include "track/frame_source.hpp"

#include <algorithm>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <optional>

namespace facedrive::pipeline
{
using aam::AamModel;
using aam::TrainingSample;
using aam::Triangle;

namespace
{

// Candide-3 and the AAM mesh refined for the landmark scheme (candide/refined_mesh.hpp): Candide's
// vertices first, then one on an edge wherever the scheme has a landmark part-way along it.
struct Mesh
{
    candide::Model model;
    candide::RefinedMesh refined;
    std::vector<Triangle> triangles; // the refined mesh's frontal ones: the AAM's triangles
};

Mesh frontal_mesh(const candide::LandmarkScheme& scheme)
{
    Mesh mesh{candide::load_default_model(), {}, {}};
    std::vector<std::array<int, 3>> frontal;
    for (int t : candide::frontal_triangles(mesh.model))
    {
        frontal.push_back(mesh.model.triangles[static_cast<std::size_t>(t)]);
    }
    mesh.refined = candide::mesh_for_scheme(mesh.model.vertex_count(), mesh.model.triangles, frontal, scheme);
    for (const auto& tri : mesh.refined.checked)
    {
        mesh.triangles.push_back({tri[0], tri[1], tri[2]});
    }
    return mesh;
}

// The AAM on the refined mesh: it records which vertices are Candide's and how the others are placed.
AamModel train_on_mesh(const std::vector<TrainingSample>& samples, const Mesh& mesh,
                       const aam::TrainingOptions& training)
{
    AamModel model = aam::train_model(samples, mesh.triangles, training);
    model.source_vertex_count = mesh.refined.base_vertex_count;
    model.added_vertices = mesh.refined.added;
    return model;
}

cv::Mat read_gray(const std::filesystem::path& file)
{
    cv::Mat gray = cv::imread(file.string(), cv::IMREAD_GRAYSCALE);
    if (gray.empty())
    {
        throw Error("cannot read image " + file.string());
    }
    return gray;
}

// The landmark refinement trained on the annotated stills (their points where the scheme maps them), on
// the AAM mesh's vertices.
aam::LandmarkRefinement train_refinement(const std::vector<TrainingSample>& samples,
                                         const std::vector<Eigen::Matrix2Xf>& points, const Mesh& mesh,
                                         const aam::LandmarkRegressorOptions& options)
{
    const candide::LandmarkScheme& scheme = mesh.refined.scheme;
    std::vector<cv::Mat> images;
    std::vector<Eigen::Matrix2Xf> mapped;
    for (std::size_t i = 0; i < samples.size(); ++i)
    {
        cv::Mat gray_f32;
        samples[i].image.convertTo(gray_f32, CV_32F);
        images.push_back(gray_f32);
        Eigen::Matrix2Xf m = points[i];
        for (Eigen::Index l = 0; l < m.cols(); ++l)
        {
            if (l >= scheme.landmark_count || !scheme.points[static_cast<std::size_t>(l)])
            {
                m.col(l).setConstant(std::numeric_limits<float>::quiet_NaN());
            }
        }
        mapped.push_back(std::move(m));
    }
    aam::LandmarkRefinement out;
    out.regressor = aam::train_landmark_regressor(images, mapped, options);
    out.landmark_count = scheme.landmark_count;
    for (int column : out.regressor.columns())
    {
        out.points.push_back(*scheme.points[static_cast<std::size_t>(column)]);
    }
    out.mesh = mesh.refined.triangles;
    return out;
}

// The largest detected face containing the landmarks' centre, if any.
std::optional<cv::Rect> face_box_for(const detect::FaceDetector& detector, const cv::Mat& gray,
                                     const Eigen::Matrix2Xf& points)
{
    const Eigen::Vector2f c = points.rowwise().mean();
    for (const cv::Rect& box : detector.detect(gray))
    {
        if (box.contains(cv::Point(static_cast<int>(c.x()), static_cast<int>(c.y()))))
        {
            return box;
        }
    }
    return std::nullopt;
}

// The training shape for `points` on the refined mesh: the Candide fit, extended, then corrected onto
// the points unless switched off.
Eigen::Matrix2Xf training_shape(const Mesh& mesh, const candide::FitResult& fit,
                                const Eigen::Matrix2Xf& points, const PipelineOptions& options)
{
    const Eigen::Matrix2Xf extended = mesh.refined.extend(fit.shape_2d);
    return options.correct_shapes
               ? candide::correct_to_landmarks(extended, mesh.refined.triangles, mesh.refined.checked,
                                               mesh.refined.scheme, points)
                     .shape
               : extended;
}

// The training shapes moved along Candide-3's units (unit_augmentation.hpp), when switched on.
void add_unit_varied_shapes(const Mesh& mesh, const std::vector<candide::FitResult>& fits,
                            const std::vector<TrainingSample>& samples, const PipelineOptions& options,
                            aam::TrainingOptions& training)
{
    if (!options.unit_augmentation)
    {
        return;
    }
    std::vector<Eigen::Matrix2Xf> shapes;
    shapes.reserve(samples.size());
    for (const TrainingSample& s : samples)
    {
        shapes.push_back(s.shape);
    }
    for (Eigen::Matrix2Xf& varied :
         unit_varied_shapes(mesh.model, mesh.refined, fits, shapes, *options.unit_augmentation))
    {
        training.shape_only_samples.push_back(std::move(varied));
    }
}

// A frame annotated automatically.
struct Candidate
{
    cv::Mat gray;
    cv::Rect box;
    Eigen::Matrix2Xf landmarks; // dlib, 2 x 68
    Eigen::Matrix2Xf shape;     // refined mesh 2D: 2 x (113 + added)
    candide::FitResult fit;     // the Candide fit (3D shape and pose) it came from
    double fit_rms_rel = 0;     // Candide fit residual relative to the box width
};

detect::FaceDetector make_detector(const PipelineOptions& o)
{
    return o.cascade.empty() ? detect::FaceDetector() : detect::FaceDetector(o.cascade);
}

detect::LandmarkDetector make_landmarker(const PipelineOptions& o)
{
    return o.predictor.empty() ? detect::LandmarkDetector() : detect::LandmarkDetector(o.predictor);
}

std::optional<Candidate> annotate(const detect::FaceDetector& faces, const detect::LandmarkDetector& marks,
                                  const cv::Mat& gray)
{
    const auto boxes = faces.detect(gray);
    if (boxes.empty())
    {
        return std::nullopt;
    }
    Candidate c;
    c.gray = gray;
    c.box = boxes.front();
    c.landmarks = marks.landmarks(gray, c.box);
    return c;
}

// The part of `image` around `shape` (a margin of half its size each side; the crop's corner on a multiple
// of `align` pixels, so every pyramid level samples the same pixels as in the whole image) and the shape
// in the crop: a view then keeps a face-sized picture, not a whole frame (480 views of 640x480 would
// hold 150 MB).
TrainingSample face_crop(const cv::Mat& image, const Eigen::Matrix2Xf& shape, int align)
{
    const Eigen::Vector2f lo = shape.rowwise().minCoeff();
    const Eigen::Vector2f hi = shape.rowwise().maxCoeff();
    const Eigen::Vector2f margin = 0.5f * (hi - lo);
    const int x0 =
        std::clamp(static_cast<int>(std::floor(lo.x() - margin.x())) / align * align, 0, image.cols);
    const int y0 =
        std::clamp(static_cast<int>(std::floor(lo.y() - margin.y())) / align * align, 0, image.rows);
    const int x1 = std::clamp(static_cast<int>(std::ceil(hi.x() + margin.x())), x0, image.cols);
    const int y1 = std::clamp(static_cast<int>(std::ceil(hi.y() + margin.y())), y0, image.rows);
    Eigen::Matrix2Xf moved = shape;
    moved.row(0).array() -= static_cast<float>(x0);
    moved.row(1).array() -= static_cast<float>(y0);
    return TrainingSample{image(cv::Rect(x0, y0, x1 - x0, y1 - y0)).clone(), moved, std::nullopt};
}

// Every sample (its training shape and Candide fit) turned through the augmentation's poses and rendered
// from its own image (turned_views.hpp): image and shape both join the model, so the appearance model
// sees the turns the shape model is given. The views have no detector box (box_to_shape ignores them).
void add_turned_views(std::vector<TrainingSample>& samples, const std::vector<candide::FitResult>& fits,
                      const Mesh& mesh, const PoseAugmentationOptions& poses, const PipelineOptions& options)
{
    const ProgressCallback& progress = options.training.progress;
    Eigen::Matrix2Xf reference = mesh.model.vertices.topRows<2>();
    reference = mesh.refined.extend(reference);
    const std::size_t frontal = samples.size();
    samples.reserve(frontal * (1 + poses.pitch_yaw_deg.size()));
    for (std::size_t i = 0; i < frontal; ++i)
    {
        report_progress(progress, "turned views", i, frontal);
        Eigen::Matrix2Xf depth(2, mesh.refined.base_vertex_count);
        depth.row(0) = candide_depth_px(fits[i], poses.depth_scale).transpose();
        depth.row(1).setZero();
        const Eigen::VectorXf depth_px = mesh.refined.extend(depth).row(0).transpose();
        const CameraShape seen = camera_shape(samples[i].shape, depth_px, fits[i].pose);
        for (const Eigen::Vector2d& offset : poses.pitch_yaw_deg)
        {
            const CameraShape turned = turn(seen, offset);
            TrainingSample view =
                face_crop(render_turned_view(samples[i].image, seen, turned, mesh.triangles, reference),
                          image_points(turned), 1 << options.training.levels);
            if (options.on_turned_view)
            {
                options.on_turned_view(i, offset, view.image, view.shape);
            }
            samples.push_back(std::move(view));
        }
    }
    report_progress(progress, "turned views", frontal, frontal);
}

// Candide fit of every candidate, drop fit failures, choose `frames` varied ones, train.
AamModel train_from_candidates(std::vector<Candidate> candidates, const Mesh& mesh,
                               const PipelineOptions& options, const std::string& source)
{
    if (candidates.size() < 2)
    {
        throw Error(source + ": faces found in only " + std::to_string(candidates.size()) +
                    " images/frames; need at least 2 to train");
    }
    const candide::LandmarkScheme scheme = candide::load_scheme("ibug68");
    candide::LandmarkFitter fitter(mesh.model, scheme);
    for (std::size_t i = 0; i < candidates.size(); ++i)
    {
        report_progress(options.training.progress, "Candide fit", i, candidates.size());
        candidates[i].fit = fitter.fit(candidates[i].landmarks);
        candidates[i].shape = training_shape(mesh, candidates[i].fit, candidates[i].landmarks, options);
        candidates[i].fit_rms_rel = candidates[i].fit.rms_px / std::max(1, candidates[i].box.width);
    }
    report_progress(options.training.progress, "Candide fit", candidates.size(), candidates.size());
    std::vector<double> rms;
    for (const auto& c : candidates)
    {
        rms.push_back(c.fit_rms_rel);
    }
    std::nth_element(rms.begin(), rms.begin() + static_cast<std::ptrdiff_t>(rms.size() / 2), rms.end());
    const double limit = options.fit_outlier_factor * rms[rms.size() / 2];
    std::vector<Candidate> good;
    for (auto& c : candidates)
    {
        if (c.fit_rms_rel <= limit)
        {
            good.push_back(std::move(c));
        }
    }
    std::vector<Eigen::Matrix2Xf> shapes;
    for (const auto& c : good)
    {
        shapes.push_back(c.landmarks);
    }
    const std::vector<int> chosen = aam::select_varied_shapes(shapes, options.frames);
    std::vector<TrainingSample> samples;
    std::vector<candide::FitResult> fits;
    for (int i : chosen)
    {
        const Candidate& c = good[static_cast<std::size_t>(i)];
        samples.push_back(TrainingSample{c.gray, c.shape, c.box});
        fits.push_back(c.fit);
    }
    aam::TrainingOptions training = options.training;
    if (options.pose_augmentation && options.pose_augmentation->shape_variance)
    {
        training.shape.retained_variance = *options.pose_augmentation->shape_variance;
    }
    if (options.pose_augmentation && options.turned_views)
    {
        add_turned_views(samples, fits, mesh, *options.pose_augmentation, options);
    }
    else if (options.pose_augmentation)
    {
        for (const Eigen::Matrix2Xf& turned : turned_shapes(fits, *options.pose_augmentation))
        {
            training.shape_only_samples.push_back(mesh.refined.extend(turned));
        }
    }
    // No unit-varied shapes here: the 40 frames chosen for their variety already span the talking face, and
    // with them franck.webm's mouth and brow FAPs were 2-3x noisier (docs/landmark-accuracy.md).
    AamModel model = train_on_mesh(samples, mesh, training);
    model.settings.source = source;
    model.settings.scheme = "auto (Viola-Jones + dlib ibug68)";
    return model;
}

} // namespace

std::vector<std::filesystem::path> list_images(const std::filesystem::path& dir)
{
    if (!std::filesystem::is_directory(dir))
    {
        throw Error("image directory " + dir.string() + " does not exist");
    }
    std::vector<std::filesystem::path> out;
    for (const auto& entry : std::filesystem::directory_iterator(dir))
    {
        if (entry.is_regular_file() && track::is_image_file(entry.path()))
        {
            out.push_back(entry.path());
        }
    }
    std::sort(out.begin(), out.end());
    if (out.empty())
    {
        throw Error("no images (png, jpg, jpeg, bmp, pgm, ppm, tif, tiff, webp) in " + dir.string());
    }
    return out;
}

std::filesystem::path landmark_file_for(const std::filesystem::path& image, const std::string& scheme)
{
    std::filesystem::path p = image;
    if (scheme == "cootes58")
    {
        return p.replace_extension(".58.pts");
    }
    if (scheme == "ibug68")
    {
        return p.replace_extension(".pts");
    }
    throw Error("unknown landmark scheme '" + scheme + "' (expected cootes58 or ibug68)");
}

AamModel train_from_annotated_images(const std::filesystem::path& dir, const std::string& scheme_name,
                                     const PipelineOptions& options)
{
    std::vector<std::filesystem::path> images;
    for (const auto& image : list_images(dir))
    {
        // Images without the scheme's landmark file (e.g. the scheme diagrams) are not training images.
        if (std::filesystem::exists(landmark_file_for(image, scheme_name)))
        {
            images.push_back(image);
        }
    }
    if (images.size() < 2)
    {
        throw Error(dir.string() + ": only " + std::to_string(images.size()) + " images have a " +
                    landmark_file_for("NAME.png", scheme_name).string() + " landmark file; need at least 2");
    }
    const candide::LandmarkScheme scheme = candide::load_scheme(scheme_name);
    const Mesh mesh = frontal_mesh(scheme);
    candide::LandmarkFitter fitter(mesh.model, scheme);
    const detect::FaceDetector detector = make_detector(options);
    std::vector<TrainingSample> samples;
    std::vector<candide::FitResult> fits;
    std::vector<Eigen::Matrix2Xf> annotations;
    for (std::size_t i = 0; i < images.size(); ++i)
    {
        report_progress(options.training.progress, "annotated images", i, images.size());
        const Eigen::Matrix2Xf& points =
            annotations.emplace_back(facedrive::read_pts(landmark_file_for(images[i], scheme_name)));
        TrainingSample sample;
        sample.image = read_gray(images[i]);
        fits.push_back(fitter.fit(points));
        sample.shape = training_shape(mesh, fits.back(), points, options);
        sample.face_box = face_box_for(detector, sample.image, points);
        samples.push_back(std::move(sample));
    }
    report_progress(options.training.progress, "annotated images", images.size(), images.size());
    aam::TrainingOptions training = options.training;
    add_unit_varied_shapes(mesh, fits, samples, options, training);
    AamModel model = train_on_mesh(samples, mesh, training);
    model.settings.source = dir.string();
    model.settings.scheme = scheme_name;
    if (options.refinement)
    {
        report_progress(options.training.progress, "landmark refinement", 0, 1);
        model.refinement = train_refinement(samples, annotations, mesh, *options.refinement);
        report_progress(options.training.progress, "landmark refinement", 1, 1);
    }
    return model;
}

AamModel train_from_images_auto(const std::filesystem::path& dir, const PipelineOptions& options)
{
    const auto images = list_images(dir);
    const detect::FaceDetector faces = make_detector(options);
    const detect::LandmarkDetector marks = make_landmarker(options);
    std::vector<Candidate> candidates;
    for (std::size_t i = 0; i < images.size(); ++i)
    {
        report_progress(options.training.progress, "detect + landmarks", i, images.size());
        if (auto c = annotate(faces, marks, read_gray(images[i])))
        {
            candidates.push_back(std::move(*c));
        }
    }
    report_progress(options.training.progress, "detect + landmarks", images.size(), images.size());
    return train_from_candidates(std::move(candidates), frontal_mesh(candide::load_scheme("ibug68")), options,
                                 dir.string());
}

AamModel train_from_video_auto(const std::filesystem::path& video, const PipelineOptions& options)
{
    if (!std::filesystem::exists(video))
    {
        throw Error("video " + video.string() + " does not exist");
    }
    cv::VideoCapture capture(video.string(), cv::CAP_FFMPEG);
    if (!capture.isOpened())
    {
        throw Error("cannot open video " + video.string() + " (unsupported format?)");
    }
    const auto reported = static_cast<long>(capture.get(cv::CAP_PROP_FRAME_COUNT));
    const long stride = reported > 0 ? std::max(1L, reported / std::max(1, options.candidates)) : 1;
    const detect::FaceDetector faces = make_detector(options);
    const detect::LandmarkDetector marks = make_landmarker(options);
    std::vector<Candidate> candidates;
    cv::Mat frame;
    cv::Mat gray;
    for (long index = 0; capture.grab(); ++index)
    {
        if (index % stride != 0)
        {
            continue;
        }
        report_progress(options.training.progress, "detect + landmarks", static_cast<std::size_t>(index),
                        static_cast<std::size_t>(std::max(0L, reported)));
        capture.retrieve(frame);
        if (frame.empty())
        {
            continue;
        }
        cv::cvtColor(frame, gray, frame.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
        if (auto c = annotate(faces, marks, gray.clone()))
        {
            candidates.push_back(std::move(*c));
        }
    }
    report_progress(options.training.progress, "detect + landmarks", 1, 1);
    return train_from_candidates(std::move(candidates), frontal_mesh(candide::load_scheme("ibug68")), options,
                                 video.string());
}

} // namespace facedrive::pipeline

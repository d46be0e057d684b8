#include "pipeline/pose_benchmark.hpp"

#include "candide/fdp_map.hpp"
#include "candide/model.hpp"
#include "core/atomic_output.hpp"
#include "core/error.hpp"
#include "detect/face_detector.hpp"
#include "render/mesh_renderer.hpp"
#include "track/fap_encoder.hpp"
#include "track/fdp_accuracy.hpp"
#include "track/frame_source.hpp"
#include "track/tracker.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <opencv2/imgproc.hpp>
#include <sstream>

namespace facedrive::pipeline
{
namespace
{

constexpr double nan = std::numeric_limits<double>::quiet_NaN();
constexpr double to_deg = 180.0 / M_PI;

double median(std::vector<double> v)
{
    v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
    if (v.empty())
    {
        return nan;
    }
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    return *mid;
}

// The angle a frame is binned by: its sweep's axis (yaw for the combined sweep).
double bin_angle(const PoseFrameResult& f)
{
    const int axis = f.segment == "pitch" ? 0 : f.segment == "roll" ? 2 : 1;
    return f.true_deg(axis);
}

std::vector<PoseBin> make_bins(const std::vector<PoseFrameResult>& frames, double width)
{
    std::map<std::pair<std::string, long>, std::vector<const PoseFrameResult*>> groups;
    std::vector<std::string> order;
    for (const PoseFrameResult& f : frames)
    {
        if (std::find(order.begin(), order.end(), f.segment) == order.end())
        {
            order.push_back(f.segment);
        }
        groups[{f.segment, std::lround(bin_angle(f) / width)}].push_back(&f);
    }
    std::vector<PoseBin> bins;
    for (const std::string& segment : order)
    {
        for (const auto& [key, members] : groups)
        {
            if (key.first != segment)
            {
                continue;
            }
            PoseBin bin;
            bin.segment = segment;
            bin.centre_deg = static_cast<double>(key.second) * width;
            std::vector<double> fp;
            std::array<std::vector<double>, 3> angle;
            for (const PoseFrameResult* f : members)
            {
                ++bin.frames;
                bin.lost += f->lost ? 1 : 0;
                fp.push_back(f->fp_error);
                for (int k = 0; k < 3; ++k)
                {
                    angle[static_cast<std::size_t>(k)].push_back(
                        std::abs(f->tracked_deg(k) - f->true_deg(k)));
                }
            }
            bin.fp_error_median = median(fp);
            for (int k = 0; k < 3; ++k)
            {
                bin.angle_error_median_deg(k) = median(angle[static_cast<std::size_t>(k)]);
            }
            bins.push_back(bin);
        }
    }
    return bins;
}

} // namespace

PoseBenchmarkResult run_pose_benchmark(const std::filesystem::path& clip_dir, const aam::AamModel& model,
                                       const PoseBenchmarkOptions& options)
{
    const PoseClipTruth truth = read_pose_clip_truth(clip_dir / "truth.json");
    const candide::Model candide_model = candide::load_default_model();
    const candide::FdpMap fdp_map = candide::load_default_fdp_map();
    const track::FdpLandmarkTable table = track::load_scheme_fdp_table("cootes58", fdp_map);
    if (truth.sweep.empty())
    {
        throw Error((clip_dir / "truth.json").string() + ": the sweep has no frames");
    }
    const auto reference = [&](const PoseClipFrame& f)
    { return (f.fdp_px.at(table.normaliser_a) - f.fdp_px.at(table.normaliser_b)).head<2>().norm(); };

    PoseBenchmarkResult result;
    result.eye_distance_px = reference(truth.sweep.front());
    track::FrameSource source((clip_dir / "sweep.mp4").string());
    const detect::FaceDetector detector;
    track::AamShapeFitter fitter(model, options.fitter);
    track::Tracker tracker(fitter, detector, options.tracker);
    track::FapEncoder encoder(candide_model, fdp_map, track::load_fap_encoder_options());
    bool neutral_set = false;
    track::Frame frame;
    const mpeg4::FapId pose_faps[3] = {mpeg4::FapId{48}, mpeg4::FapId{49}, mpeg4::FapId{50}};
    for (std::size_t i = 0; i < truth.sweep.size() && source.next(frame); ++i)
    {
        report_progress(options.progress, "pose benchmark", i, truth.sweep.size());
        const PoseClipFrame& t = truth.sweep[i];
        const track::TrackedFrame& tracked = tracker.process(frame.gray_u8, frame.gray_f32);
        PoseFrameResult r;
        r.segment = t.segment;
        r.true_deg = t.angles_deg;
        r.lost = tracked.status == track::FrameStatus::Lost;
        r.quality = tracked.quality;
        r.tracked_deg.setConstant(nan);
        r.fp_error = nan;
        if (!r.lost)
        {
            if (!neutral_set)
            {
                // The sweep starts frontal: the first tracked frame is the neutral (angles relative to it).
                encoder.set_neutral(tracked.shape);
                neutral_set = true;
            }
            const mpeg4::FapFrame faps = encoder.encode(tracked.shape, static_cast<int>(i));
            for (int k = 0; k < 3; ++k)
            {
                r.tracked_deg(k) = faps.value(pose_faps[k]) * 1e-5 * to_deg;
            }
            double sum = 0;
            for (const track::FdpLandmarkPair& p : table.points)
            {
                const auto it = t.fdp_px.find(p.fdp);
                const auto fitted = fdp_map.position_2d(p.fdp, tracked.shape);
                if (it == t.fdp_px.end() || it->second.z() < 0.5 || !fitted)
                {
                    continue;
                }
                sum += (fitted->cast<double>() - it->second.head<2>()).norm();
                ++r.fp_visible;
            }
            if (r.fp_visible > 0)
            {
                r.fp_error = sum / r.fp_visible / result.eye_distance_px;
            }
        }
        result.frames.push_back(r);
    }
    report_progress(options.progress, "pose benchmark", truth.sweep.size(), truth.sweep.size());
    result.bins = make_bins(result.frames, options.bin_width_deg);
    return result;
}

std::string pose_benchmark_table(const PoseBenchmarkResult& result)
{
    std::ostringstream out;
    out << "| sweep | bin (deg) | frames | lost | FP error (eye dist.) | pitch err (deg) | yaw err (deg) | "
           "roll err (deg) |\n|---|---:|---:|---:|---:|---:|---:|---:|\n";
    char line[256];
    for (const PoseBin& b : result.bins)
    {
        std::snprintf(line, sizeof line, "| %s | %+.0f | %d | %d | %.3f | %.1f | %.1f | %.1f |\n",
                      b.segment.c_str(), b.centre_deg, b.frames, b.lost, b.fp_error_median,
                      b.angle_error_median_deg(0), b.angle_error_median_deg(1), b.angle_error_median_deg(2));
        out << line;
    }
    return out.str();
}

void write_pose_benchmark_frames(const std::filesystem::path& csv, const PoseBenchmarkResult& result)
{
    write_file_atomically(
        csv,
        [&](std::ostream& out)
        {
            out << "frame,segment,true_pitch,true_yaw,true_roll,pitch,yaw,roll,lost,quality,"
                   "fp_error\n";
            char line[256];
            for (std::size_t i = 0; i < result.frames.size(); ++i)
            {
                const PoseFrameResult& f = result.frames[i];
                std::snprintf(line, sizeof line, "%zu,%s,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f,%d,%.3f,%.4f\n", i,
                              f.segment.c_str(), f.true_deg(0), f.true_deg(1), f.true_deg(2),
                              f.tracked_deg(0), f.tracked_deg(1), f.tracked_deg(2), f.lost ? 1 : 0, f.quality,
                              f.fp_error);
                out << line;
            }
        });
}

void write_pose_benchmark_plot(const std::filesystem::path& png, const PoseBenchmarkResult& result)
{
    const int rows = 3, row_h = 160, margin = 30;
    const int n = static_cast<int>(result.frames.size());
    const int width = std::max(400, std::min(2400, 2 * n + 2 * margin));
    cv::Mat img(rows * row_h + margin, width, CV_8UC3, cv::Scalar(255, 255, 255));
    const char* names[3] = {"pitch (FAP 48)", "yaw (FAP 49)", "roll (FAP 50)"};
    const auto x_of = [&](int i) { return margin + (width - 2 * margin) * i / std::max(1, n - 1); };
    for (int k = 0; k < 3; ++k)
    {
        const int y0 = margin / 2 + k * row_h + row_h / 2;
        const auto y_of = [&](double deg) { return y0 - static_cast<int>(deg / 50.0 * (row_h / 2 - 8)); };
        cv::line(img, {margin, y0}, {width - margin, y0}, cv::Scalar(200, 200, 200));
        cv::putText(img, names[k], {margin, y0 - row_h / 2 + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
                    cv::Scalar(0, 0, 0), 1);
        for (int i = 1; i < n; ++i)
        {
            const PoseFrameResult& a = result.frames[static_cast<std::size_t>(i - 1)];
            const PoseFrameResult& b = result.frames[static_cast<std::size_t>(i)];
            cv::line(img, {x_of(i - 1), y_of(a.true_deg(k))}, {x_of(i), y_of(b.true_deg(k))},
                     cv::Scalar(0, 0, 0), 1);
            if (!a.lost && !b.lost)
            {
                cv::line(img, {x_of(i - 1), y_of(a.tracked_deg(k))}, {x_of(i), y_of(b.tracked_deg(k))},
                         cv::Scalar(200, 80, 0), 2);
            }
            if (b.lost)
            {
                cv::line(img, {x_of(i), y0 + row_h / 2 - 12}, {x_of(i), y0 + row_h / 2 - 4},
                         cv::Scalar(0, 0, 255), 2);
            }
        }
    }
    cv::putText(img, "black: true angle, blue: tracked, red ticks: lost frames (+-50 deg full scale)",
                {margin, rows * row_h + margin / 2}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1);
    render::write_image(png, img);
}

} // namespace facedrive::pipeline

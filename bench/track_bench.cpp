// Tracking speed on the real clip (franck.webm, FGNet Talking Face), scaled from 360x288 to 320x240 so the
// face is about 120 px wide as in issue 5:
//  - POIC fit per frame when tracking (each frame starts from the previous frame's fit), median over a
//    clip segment, against dlib's 68-point shape predictor on the same frames and Viola-Jones boxes;
//  - frames/s of the whole `track` run against dlib's whole run the same way (report_whole_runs below).
// The model is $FACEDRIVE_BENCH_AAM, else out/franck.aam when present (facedrive train --video franck.webm
// --auto), else one trained here (automatic dlib annotation, about 20 s) and kept in the temp folder.
// OpenCV runs single-threaded so every figure is one core.
// Prints the medians and the ratio first, then runs the Google Benchmark cases.
#include "aam/model_file.hpp"
#include "core/assets.hpp"
#include "detect/face_detector.hpp"
#include "detect/landmark_detector.hpp"
#include "pipeline/training_pipeline.hpp"
#include "track/aam_fitter.hpp"
#include "track/frame_prefetch.hpp"
#include "track/frame_source.hpp"
#include "track/track_run.hpp"

#include <algorithm>
#include <benchmark/benchmark.h>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <optional>

namespace
{
using namespace facedrive;
namespace fs = std::filesystem;

constexpr int first_frame = 100; // a talking segment with head motion
constexpr int segment_frames = 300;

struct BenchFrame
{
    cv::Mat gray_u8, gray_f32;
};

fs::path model_path()
{
    static const fs::path path = []
    {
        if (const char* env = std::getenv("FACEDRIVE_BENCH_AAM"))
        {
            return fs::path(env);
        }
        if (fs::exists("out/franck.aam"))
        {
            return fs::path("out/franck.aam");
        }
        const fs::path trained = fs::temp_directory_path() / "facedrive_track_bench_franck.aam";
        if (!fs::exists(trained))
        {
            std::fprintf(stderr, "training a model from franck.webm (no out/franck.aam)...\n");
            pipeline::PipelineOptions options;
            aam::save_model(pipeline::train_from_video_auto(asset_path("video/franck.webm"), options),
                            trained);
        }
        return trained;
    }();
    return path;
}

const aam::AamModel& model()
{
    static const aam::AamModel m = aam::load_model(model_path());
    return m;
}

const std::vector<BenchFrame>& frames()
{
    static const std::vector<BenchFrame> all = []
    {
        cv::VideoCapture video(asset_path("video/franck.webm").string());
        std::vector<BenchFrame> out;
        cv::Mat bgr, small;
        for (int i = 0; video.read(bgr) && static_cast<int>(out.size()) < segment_frames; ++i)
        {
            if (i < first_frame)
            {
                continue;
            }
            cv::resize(bgr, small, {320, 240}, 0, 0, cv::INTER_AREA);
            BenchFrame f;
            cv::cvtColor(small, f.gray_u8, cv::COLOR_BGR2GRAY);
            f.gray_u8.convertTo(f.gray_f32, CV_32F);
            out.push_back(std::move(f));
        }
        return out;
    }();
    return all;
}

const detect::FaceDetector& detector()
{
    static const detect::FaceDetector d;
    return d;
}

// The Viola-Jones box of every frame (the previous one's when a frame has none).
const std::vector<cv::Rect>& boxes()
{
    static const std::vector<cv::Rect> all = []
    {
        std::vector<cv::Rect> out;
        cv::Rect last(100, 60, 120, 120);
        for (const auto& f : frames())
        {
            const auto found = detector().detect(f.gray_u8);
            last = found.empty() ? last : found.front();
            out.push_back(last);
        }
        return out;
    }();
    return all;
}

// CPU time of this thread in ms: on a shared machine wall time measures the neighbours too.
double thread_cpu_ms()
{
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

double median(std::vector<double> v)
{
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    return v[v.size() / 2];
}

struct FitTimes
{
    std::vector<double> fit_ms;
    int lost = 0;
    double iterations = 0;
};

// Tracks the segment (each fit starts from the previous one; from the detection box when lost).
FitTimes time_poic(const track::AamFitterOptions& options = {})
{
    track::AamShapeFitter fitter(model(), options);
    FitTimes t;
    t.fit_ms.reserve(frames().size());
    Eigen::Matrix2Xf last;
    track::FitOutcome r;
    for (std::size_t i = 0; i < frames().size(); ++i)
    {
        const double t0 = thread_cpu_ms();
        if (last.cols() > 0)
        {
            fitter.fit_from_shape(frames()[i].gray_f32, last, r);
        }
        else
        {
            fitter.fit_from_box(frames()[i].gray_f32, boxes()[i], r);
        }
        t.fit_ms.push_back(thread_cpu_ms() - t0);
        t.iterations += r.iterations;
        const bool ok = r.converged && r.quality >= track::TrackerOptions{}.min_quality;
        t.lost += ok ? 0 : 1;
        last = ok ? r.shape : Eigen::Matrix2Xf();
    }
    t.iterations /= static_cast<double>(frames().size());
    return t;
}

std::vector<double> time_dlib(const detect::LandmarkDetector& dlib)
{
    std::vector<double> ms;
    for (std::size_t i = 0; i < frames().size(); ++i)
    {
        const double t0 = thread_cpu_ms();
        benchmark::DoNotOptimize(dlib.landmarks(frames()[i].gray_u8, boxes()[i]));
        ms.push_back(thread_cpu_ms() - t0);
    }
    return ms;
}

void BM_PoicTrackFrame320x240(benchmark::State& state)
{
    track::AamShapeFitter fitter(model());
    Eigen::Matrix2Xf last = fitter.fit_from_box(frames()[0].gray_f32, boxes()[0]).shape;
    track::FitOutcome r;
    std::size_t i = 0;
    for (auto _ : state)
    {
        i = (i + 1) % frames().size();
        fitter.fit_from_shape(frames()[i].gray_f32, last, r);
        if (i == 0 || !r.converged)
        {
            fitter.fit_from_box(frames()[i].gray_f32, boxes()[i], r);
        }
        last = r.shape;
        benchmark::DoNotOptimize(last.data());
    }
}
BENCHMARK(BM_PoicTrackFrame320x240)->Unit(benchmark::kMicrosecond)->MinTime(1.0);

void BM_Dlib68Frame320x240(benchmark::State& state)
{
    static const detect::LandmarkDetector dlib;
    std::size_t i = 0;
    for (auto _ : state)
    {
        i = (i + 1) % frames().size();
        benchmark::DoNotOptimize(dlib.landmarks(frames()[i].gray_u8, boxes()[i]));
    }
}
BENCHMARK(BM_Dlib68Frame320x240)->Unit(benchmark::kMicrosecond)->MinTime(1.0);

void BM_ViolaJonesFrame320x240(benchmark::State& state)
{
    std::size_t i = 0;
    for (auto _ : state)
    {
        i = (i + 1) % frames().size();
        benchmark::DoNotOptimize(detector().detect(frames()[i].gray_u8));
    }
}
BENCHMARK(BM_ViolaJonesFrame320x240)->Unit(benchmark::kMicrosecond)->MinTime(1.0);

// Whole runs on the clip at its own 360x288, each the same way around one decoder: frames from
// track::FrameSource decoded ahead on a second thread (track::FramePrefetcher), then
//  - facedrive: `facedrive track --points --fap` (detection on the first frame and when lost, POIC fit from
//    the previous frame, irises, JSONL per frame, FAP encoding and .fap at the end);
//  - dlib: Viola-Jones on the first frame, then each frame's box from the previous frame's 68 points (the
//    cheapest box a predictor can have: no detection per frame), and the 68-point shape predictor; it writes
//    nothing, so the ratio flatters dlib.
// Frames/s of the loop's wall time (the pipelining counts) and of process CPU time, median of 3, runs
// alternating. FACEDRIVE_BENCH_FRAMES: frames per run (default 1500; 0: the whole clip).
struct RunSpeed
{
    double wall_fps = 0;
    double cpu_fps = 0;
    std::size_t frames = 0;
    std::size_t lost = 0;
};

double process_cpu_s()
{
    return static_cast<double>(std::clock()) / CLOCKS_PER_SEC;
}

std::size_t whole_run_frames()
{
    const char* env = std::getenv("FACEDRIVE_BENCH_FRAMES");
    return env != nullptr ? static_cast<std::size_t>(std::atol(env)) : 1500;
}

RunSpeed facedrive_whole_run()
{
    track::TrackRunOptions options;
    options.model = model_path();
    options.input = asset_path("video/franck.webm").string();
    options.points = fs::temp_directory_path() / "facedrive_track_bench.jsonl";
    options.fap = fs::temp_directory_path() / "facedrive_track_bench.fap";
    options.max_frames = whole_run_frames();
    const double cpu0 = process_cpu_s();
    const track::TrackRunSummary s = track::run_track(options); // the loop's wall time excludes loading
    const double cpu_s = process_cpu_s() - cpu0;
    return {s.frames_per_second(), static_cast<double>(s.frames) / cpu_s, s.frames, s.lost};
}

RunSpeed dlib_whole_run(const detect::LandmarkDetector& dlib)
{
    track::FrameSource source(asset_path("video/franck.webm").string());
    const double cpu0 = process_cpu_s();
    const auto start = std::chrono::steady_clock::now();
    track::FramePrefetcher frames(source, whole_run_frames());
    RunSpeed speed;
    std::optional<cv::Rect> box;
    while (const track::Frame* frame = frames.next())
    {
        if (!box)
        {
            const std::vector<cv::Rect> found = detector().detect(frame->gray_u8);
            if (!found.empty())
            {
                box = found.front();
            }
        }
        ++speed.frames;
        if (!box)
        {
            ++speed.lost;
            continue;
        }
        const Eigen::Matrix2Xf points = dlib.landmarks(frame->gray_u8, *box);
        const Eigen::Vector2f lo = points.rowwise().minCoeff();
        const Eigen::Vector2f hi = points.rowwise().maxCoeff();
        box = cv::Rect(cv::Point(static_cast<int>(lo.x()), static_cast<int>(lo.y())),
                       cv::Point(static_cast<int>(hi.x()), static_cast<int>(hi.y())));
        if (box->width < 16 || box->height < 16)
        {
            box.reset();
        }
    }
    frames.stop();
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    speed.wall_fps = static_cast<double>(speed.frames) / wall_s;
    speed.cpu_fps = static_cast<double>(speed.frames) / (process_cpu_s() - cpu0);
    return speed;
}

void report_whole_runs()
{
    const detect::LandmarkDetector dlib;
    (void)dlib_whole_run(dlib); // warm-up: pages the predictor's trees and the decoder in
    std::vector<double> ours_wall, ours_cpu, dlib_wall, dlib_cpu;
    RunSpeed ours, theirs;
    for (int run = 0; run < 3; ++run)
    {
        ours = facedrive_whole_run();
        theirs = dlib_whole_run(dlib);
        ours_wall.push_back(ours.wall_fps);
        ours_cpu.push_back(ours.cpu_fps);
        dlib_wall.push_back(theirs.wall_fps);
        dlib_cpu.push_back(theirs.cpu_fps);
    }
    const double ow = median(ours_wall), oc = median(ours_cpu), dw = median(dlib_wall), dc = median(dlib_cpu);
    std::printf("whole run, franck.webm 360x288, %zu frames, median of 3:\n"
                "  facedrive track (decode + detect/init + fit + irises + JSONL + FAP): %.1f frames/s wall, "
                "%.1f frames/s of CPU time; lost %zu\n"
                "  dlib (decode + box + 68-point predictor):                          %.1f frames/s wall, "
                "%.1f frames/s of CPU time\n"
                "  ratio facedrive / dlib: %.2f wall, %.2f CPU time\n",
                ours.frames, ow, oc, ours.lost, dw, dc, ow / dw, oc / dc);
}
} // namespace

int main(int argc, char** argv)
{
    cv::setNumThreads(1);
    std::printf("model %s, %zu frames of franck.webm from frame %d at 320x240\n", model_path().c_str(),
                frames().size(), first_frame);
    (void)time_poic(); // warm-up, as for dlib
    const FitTimes poic = time_poic();
    const detect::LandmarkDetector dlib;
    (void)time_dlib(dlib); // warm-up: the first pass pages the 100 MB of trees in
    const std::vector<double> dlib_ms = time_dlib(dlib);
    track::AamFitterOptions constrained;
    constrained.constraint_3d = aam::Shape3dConstraintOptions{};
    (void)time_poic(constrained);
    const FitTimes poic_3d = time_poic(constrained);
    const double poic_median = median(poic.fit_ms);
    const double dlib_median = median(dlib_ms);
    const double poic_3d_median = median(poic_3d.fit_ms);
    std::printf("POIC fit per frame (tracking, one core, thread CPU time): median %.3f ms, %.1f "
                "iterations/frame, %d of %zu frames "
                "below the quality threshold\n",
                poic_median, poic.iterations, poic.lost, frames().size());
    std::printf("dlib 68-point predictor per frame (same frames and boxes): median %.3f ms\n", dlib_median);
    std::printf("ratio dlib / POIC: %.2f (POIC is %s)\n", dlib_median / poic_median,
                poic_median < dlib_median ? "faster" : "slower");
    std::printf("POIC with the 2D+3D constraint: median %.3f ms, %.1f iterations/frame, %d below the "
                "threshold; ratio dlib / constrained POIC: %.2f\n",
                poic_3d_median, poic_3d.iterations, poic_3d.lost, dlib_median / poic_3d_median);
    report_whole_runs();
    std::fflush(stdout);
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}

// Tracking speed on the real clip (franck.webm, FGNet Talking Face), scaled from 360x288 to 320x240 so the
// face is about 120 px wide as in issue 5:
//  - POIC fit per frame when tracking (each frame starts from the previous frame's fit), median over a
//    clip segment, against dlib's 68-point shape predictor on the same frames and Viola-Jones boxes;
//  - frames/s of the whole `track` run (decode + fit + JSONL output) at the clip's own size.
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
#include "track/track_run.hpp"

#include <algorithm>
#include <benchmark/benchmark.h>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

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
    Eigen::Matrix2Xf last;
    for (std::size_t i = 0; i < frames().size(); ++i)
    {
        const double t0 = thread_cpu_ms();
        track::FitOutcome r = last.cols() > 0 ? fitter.fit_from_shape(frames()[i].gray_f32, last)
                                              : fitter.fit_from_box(frames()[i].gray_f32, boxes()[i]);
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
    std::size_t i = 0;
    for (auto _ : state)
    {
        i = (i + 1) % frames().size();
        track::FitOutcome r = fitter.fit_from_shape(frames()[i].gray_f32, last);
        if (i == 0 || !r.converged)
        {
            r = fitter.fit_from_box(frames()[i].gray_f32, boxes()[i]);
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

// The whole run on the clip's first 500 frames at its own 360x288 (decode + fit + JSONL).
void report_track_run()
{
    track::TrackRunOptions options;
    options.model = model_path();
    options.input = asset_path("video/franck.webm").string();
    options.points = fs::temp_directory_path() / "facedrive_track_bench.jsonl";
    options.max_frames = 500;
    const auto start = std::clock();
    const auto s = track::run_track(options);
    const double cpu_s = static_cast<double>(std::clock() - start) / CLOCKS_PER_SEC;
    std::printf(
        "track run (decode + fit + JSONL), 360x288, %zu frames: %.1f frames/s wall (%.2f ms/frame wall in "
        "the tracker), %.1f frames/s of CPU time including model and cascade loading; lost %zu, "
        "redetected %zu\n",
        s.frames, s.frames_per_second(), 1000.0 * s.tracker_seconds / std::max<std::size_t>(1, s.frames),
        static_cast<double>(s.frames) / cpu_s, s.lost, s.redetected);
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
    report_track_run();
    std::fflush(stdout);
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}

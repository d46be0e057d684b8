// POIC fitting speed per frame (issue 5): a person-specific AAM tracking the real clip franck.webm scaled to
// 320x240, each frame started from the previous fit, against dlib's 68-point shape predictor on the same
// frames and Viola-Jones boxes. Prints the median times and their ratio, then runs the same two loops as
// Google Benchmarks.
//   bench_fit [MODEL.aam] [--overlay DIR] [benchmark flags]
// Without MODEL, a model is trained from the clip first (about half a minute) and cached in /tmp.
#include "aam/model_file.hpp"
#include "aam/poic_fitter.hpp"
#include "core/assets.hpp"
#include "detect/face_detector.hpp"
#include "detect/landmark_detector.hpp"
#include "pipeline/training_pipeline.hpp"

#include <algorithm>
#include <benchmark/benchmark.h>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

namespace
{
using namespace facedrive;
using Clock = std::chrono::steady_clock;

struct Clip
{
    std::vector<cv::Mat> gray_u8;
    std::vector<cv::Mat> gray_f32;
    std::vector<cv::Rect> boxes; // Viola-Jones per frame (empty rect: none)
};

Clip& clip()
{
    static Clip c;
    return c;
}
aam::AamModel& model()
{
    static aam::AamModel m;
    return m;
}

void load_clip(int frames)
{
    cv::VideoCapture capture(asset_path("video/franck.webm").string());
    const detect::FaceDetector faces;
    cv::Mat frame, gray, small;
    while (static_cast<int>(clip().gray_u8.size()) < frames && capture.read(frame))
    {
        cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
        cv::resize(gray, small, cv::Size(320, 240), 0, 0, cv::INTER_AREA);
        clip().gray_u8.push_back(small.clone());
        cv::Mat f;
        small.convertTo(f, CV_32F);
        clip().gray_f32.push_back(f);
        const auto boxes = faces.detect(small);
        clip().boxes.push_back(boxes.empty() ? cv::Rect() : boxes.front());
    }
}

double median(std::vector<double> v)
{
    std::sort(v.begin(), v.end());
    return v.empty() ? 0 : v[v.size() / 2];
}

void draw(cv::Mat& canvas, const Eigen::Matrix2Xf& shape, const std::vector<aam::Triangle>& triangles,
          cv::Scalar colour)
{
    for (const auto& t : triangles)
    {
        for (int k = 0; k < 3; ++k)
        {
            const auto a = shape.col(t[k]);
            const auto b = shape.col(t[(k + 1) % 3]);
            cv::line(canvas, cv::Point2f(a.x(), a.y()), cv::Point2f(b.x(), b.y()), colour, 1, cv::LINE_AA);
        }
    }
}

void report(const std::string& overlay_dir)
{
    const Clip& c = clip();
    aam::PoicFitter fitter(model());
    const detect::LandmarkDetector dlib;
    std::vector<double> fit_ms, dlib_ms;
    std::vector<cv::Mat> sheet;
    aam::FitParams params;
    bool have = false;
    int lost = 0, iterations = 0, redetections = 0;
    double residual_sum = 0;
    for (std::size_t i = 0; i < c.gray_f32.size(); ++i)
    {
        if (!have)
        {
            if (c.boxes[i].empty())
            {
                continue;
            }
            params = fitter.start_from_box(c.boxes[i]);
            ++redetections;
        }
        const auto t0 = Clock::now();
        const aam::FitResult r = fitter.fit(c.gray_f32[i], params);
        fit_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
        iterations += r.iterations;
        residual_sum += r.quality.residual;
        have = r.status != aam::FitStatus::Diverged && r.quality.score > 0.2f;
        lost += have ? 0 : 1;
        params = r.params;
        if (!c.boxes[i].empty())
        {
            const auto t1 = Clock::now();
            const Eigen::Matrix2Xf marks = dlib.landmarks(c.gray_u8[i], c.boxes[i]);
            dlib_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t1).count());
            benchmark::DoNotOptimize(marks.data());
        }
        if (!overlay_dir.empty() && i % 25 == 0 && sheet.size() < 12)
        {
            cv::Mat canvas;
            cv::cvtColor(c.gray_u8[i], canvas, cv::COLOR_GRAY2BGR);
            draw(canvas, r.shape, model().levels[0].shape.triangles,
                 have ? cv::Scalar(0, 255, 0) : cv::Scalar(0, 0, 255));
            char text[96];
            std::snprintf(text, sizeof text, "frame %zu  res %.2f  score %.2f  it %d", i, r.quality.residual,
                          r.quality.score, r.iterations);
            cv::putText(canvas, text, cv::Point(4, 14), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                        cv::Scalar(0, 255, 255));
            sheet.push_back(canvas);
        }
    }
    const double fit = median(fit_ms);
    const double marks = median(dlib_ms);
    std::printf(
        "POIC fit (tracking, 320x240, %zu frames): median %.3f ms/frame, mean %.1f iterations, mean residual "
        "%.3f, lost %d, (re)starts from detection %d\n",
        fit_ms.size(), fit, static_cast<double>(iterations) / std::max<std::size_t>(1, fit_ms.size()),
        residual_sum / std::max<std::size_t>(1, fit_ms.size()), lost, redetections);
    std::printf(
        "dlib 68-point predictor on the same frames and boxes: median %.3f ms/frame; dlib / POIC = %.2f\n",
        marks, fit > 0 ? marks / fit : 0.0);
    if (!sheet.empty())
    {
        while (sheet.size() % 4 != 0)
        {
            sheet.push_back(cv::Mat::zeros(sheet.front().size(), sheet.front().type()));
        }
        std::vector<cv::Mat> rows;
        for (std::size_t r = 0; r < sheet.size(); r += 4)
        {
            cv::Mat row;
            cv::hconcat(std::vector<cv::Mat>(sheet.begin() + static_cast<long>(r),
                                             sheet.begin() + static_cast<long>(r) + 4),
                        row);
            rows.push_back(row);
        }
        cv::Mat out;
        cv::vconcat(rows, out);
        const std::string path = overlay_dir + "/fit_bench_tracking.png";
        cv::imwrite(path, out);
        std::printf("overlay contact sheet: %s\n", path.c_str());
    }
}

void bm_poic_fit_tracking(benchmark::State& state)
{
    aam::PoicFitter fitter(model());
    const Clip& c = clip();
    std::size_t i = 0;
    while (c.boxes[i].empty())
    {
        ++i;
    }
    aam::FitParams params = fitter.start_from_box(c.boxes[i]);
    for (auto _ : state)
    {
        const aam::FitResult r = fitter.fit(c.gray_f32[i], params);
        params = r.params;
        benchmark::DoNotOptimize(r.quality.residual);
        i = (i + 1) % c.gray_f32.size();
        if (i == 0)
        {
            params = fitter.start_from_box(c.boxes[0].empty() ? cv::Rect(110, 60, 110, 110) : c.boxes[0]);
        }
    }
}

void bm_dlib_landmarks(benchmark::State& state)
{
    static const detect::LandmarkDetector dlib;
    const Clip& c = clip();
    std::size_t i = 0;
    for (auto _ : state)
    {
        if (!c.boxes[i].empty())
        {
            const Eigen::Matrix2Xf marks = dlib.landmarks(c.gray_u8[i], c.boxes[i]);
            benchmark::DoNotOptimize(marks.data());
        }
        i = (i + 1) % c.gray_u8.size();
    }
}

} // namespace

int main(int argc, char** argv)
{
    std::string model_path;
    std::string overlay_dir;
    std::vector<char*> rest = {argv[0]};
    for (int i = 1; i < argc; ++i)
    {
        if (std::strcmp(argv[i], "--overlay") == 0 && i + 1 < argc)
        {
            overlay_dir = argv[++i];
        }
        else if (argv[i][0] != '-' && model_path.empty())
        {
            model_path = argv[i];
        }
        else
        {
            rest.push_back(argv[i]);
        }
    }
    try
    {
        if (model_path.empty())
        {
            model_path = "/tmp/facedrive_bench_franck.aam";
            if (!std::filesystem::exists(model_path))
            {
                std::printf("training %s from franck.webm ...\n", model_path.c_str());
                aam::save_model(pipeline::train_from_video_auto(asset_path("video/franck.webm"),
                                                                pipeline::PipelineOptions{}),
                                model_path);
            }
        }
        model() = aam::load_model(model_path);
        load_clip(300);
        report(overlay_dir);
    }
    catch (const std::exception& e)
    {
        std::fprintf(stderr, "bench_fit: %s\n", e.what());
        return 1;
    }
    int rest_argc = static_cast<int>(rest.size());
    benchmark::Initialize(&rest_argc, rest.data());
    benchmark::RegisterBenchmark("poic_fit_tracking_320x240", bm_poic_fit_tracking)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark("dlib_68_landmarks_320x240", bm_dlib_landmarks)
        ->Unit(benchmark::kMillisecond);
    benchmark::RunSpecifiedBenchmarks();
    return 0;
}

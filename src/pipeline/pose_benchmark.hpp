// The pose benchmark (docs/pose-benchmark.md): a person-specific AAM trained automatically on a rendered
// clip's frontal-ish part (pose_clip.hpp) tracks its sweep; every frame is scored against the ground
// truth: lost or not, the error of the tracked feature points against the rendered ones (the 13 points
// of data/track/cootes58_fdp.json, visible ones only, normalised by the frontal outer-eye-corner
// distance), and the error of the tracker's head rotation (FAPs 48-50, relative to the sweep's first,
// frontal frame) against the true angles. Results are grouped in pose bins per sweep.
#pragma once

#include "aam/model.hpp"
#include "core/progress.hpp"
#include "pipeline/pose_clip.hpp"
#include "track/aam_fitter.hpp"

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace facedrive::pipeline
{

struct PoseBenchmarkOptions
{
    track::AamFitterOptions fitter;
    track::TrackerOptions tracker;
    double bin_width_deg = 10; // bins centred on 0, +-10, +-20, ...
    ProgressCallback progress;
};

struct PoseFrameResult
{
    std::string segment;
    Eigen::Vector3d true_deg = Eigen::Vector3d::Zero();    // (pitch, yaw, roll)
    Eigen::Vector3d tracked_deg = Eigen::Vector3d::Zero(); // FAPs 48-50 in degrees; NaN when lost
    bool lost = true;
    double quality = 0;  // the tracker's fit quality (of the best rejected attempt when lost)
    double fp_error = 0; // mean visible feature-point error / frontal eye-corner distance (NaN when lost)
    int fp_visible = 0;
};

struct PoseBin
{
    std::string segment; // the sweep ("yaw", ...); combined sweeps are binned by yaw
    double centre_deg = 0;
    int frames = 0, lost = 0;
    double fp_error_median = 0;                                       // over tracked frames (NaN when none)
    Eigen::Vector3d angle_error_median_deg = Eigen::Vector3d::Zero(); // |tracked - true| per axis
};

struct PoseBenchmarkResult
{
    std::vector<PoseFrameResult> frames;
    std::vector<PoseBin> bins;
    double eye_distance_px = 0; // frontal reference distance
};

// Scores a tracked clip. Throws Error for a clip folder without train.mp4 / sweep.mp4 / truth.json.
[[nodiscard]] PoseBenchmarkResult run_pose_benchmark(const std::filesystem::path& clip_dir,
                                                     const aam::AamModel& model,
                                                     const PoseBenchmarkOptions& options = {});

// The bins of a result as a Markdown table (one row per bin).
[[nodiscard]] std::string pose_benchmark_table(const PoseBenchmarkResult& result);

// One line per frame: segment, true and tracked angles, lost, quality, feature-point error (CSV, atomic).
void write_pose_benchmark_frames(const std::filesystem::path& csv, const PoseBenchmarkResult& result);

// A plot of true (thin) and tracked (thick) angles per frame with lost frames marked, PNG, atomic.
void write_pose_benchmark_plot(const std::filesystem::path& png, const PoseBenchmarkResult& result);

} // namespace facedrive::pipeline

// Rendered head-pose clips with ground truth (the pose benchmark's input, docs/pose-benchmark.md): a head
// description's mesh (its colour map applied) turned through yaw, pitch and roll sweeps, alone and
// combined, in front of a fixed camera, over a plain or a cluttered background, optionally with a facial
// expression stream played on an animatable face model (.afm.glb from `build-head`). Two videos come out:
// a short frontal-ish part for training (small random head motion) and the sweep, each with the true
// angles and the projected feature points (FDPs) of every frame. Everything random comes from one seed.
//
// Angles follow the MPEG-4 player's convention (mpeg4::head_rotation, docs/head-pose.md): in the face
// frame
// (+X the face's left, +Y up, +Z gaze), R = R_yaw(+Y) * R_pitch(+X) * R_roll(+Z) about FDP 7.1 (the top of
// the spine; midway between the ear lobes when the head has no 7.1); pitch > 0 turns the face down, yaw > 0
// toward its own left (the image's right), roll > 0 tips the top toward the face's right (the image's left).
// Degrees in files.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace facedrive::pipeline
{

enum class ClipBackground
{
    Plain,
    Cluttered
};

struct PoseClipOptions
{
    int width = 640, height = 480;
    double frame_rate = 25;
    double step_deg = 1.5; // largest angle change per frame in the sweeps
    std::vector<std::string> sweeps = {"yaw", "pitch", "roll", "combined"};
    double yaw_max_deg = 45, pitch_max_deg = 30, roll_max_deg = 30;
    int training_frames = 60;           // the frontal-ish part
    double training_max_deg = 8;        // its head motion stays within this many degrees per axis
    double face_height_fraction = 0.42; // chin-to-brow height of the frontal face relative to the image
    ClipBackground background = ClipBackground::Plain;
    unsigned seed = 1;
    std::optional<std::filesystem::path> face_model; // .afm.glb of the same head: expressions
    std::optional<std::filesystem::path> expression; // .fap played (looped) on the face model
    int supersample = 2;
};

// One frame's ground truth.
struct PoseClipFrame
{
    std::string segment;                           // "train", "yaw", "pitch", "roll", "combined"
    Eigen::Vector3d angles_deg;                    // (pitch, yaw, roll), the convention above
    std::map<std::string, Eigen::Vector3d> fdp_px; // "3.5" -> (x, y, visible 0/1), pixel centres at .5
};

struct PoseClipTruth
{
    std::string head;
    int width = 0, height = 0;
    double frame_rate = 0;
    unsigned seed = 0;
    std::vector<PoseClipFrame> train; // frames of train.mp4
    std::vector<PoseClipFrame> sweep; // frames of sweep.mp4
};

// Renders DIR/train.mp4, DIR/sweep.mp4 and DIR/truth.json (all atomic). Throws Error naming the file
// for an unreadable head, face model or expression, or a face model that does not match the head's mesh.
PoseClipTruth make_pose_clip(const std::filesystem::path& head_description,
                             const std::filesystem::path& out_dir, const PoseClipOptions& options);

// Reads DIR/truth.json. Throws Error "FILE: what is wrong".
[[nodiscard]] PoseClipTruth read_pose_clip_truth(const std::filesystem::path& truth_json);

} // namespace facedrive::pipeline

// Playing an MPEG-4 FAP stream on an animatable face model (the paper's player): every frame is blended
// (afm::FapBlender: morph targets, visemes/expressions, rigid eye and head rotation) and rendered offscreen
// at the stream's frame rate into an MP4 or a directory of PNG frames, optionally beside a source panel
// (e.g. the tracked video, as in the paper's Fig. 1); or baked into an animated glTF for Blender/three.js.
// Rendering and video encoding run as a two-stage pipeline on two threads (PlayOptions::pipelined).
#pragma once

#include "afm/blend.hpp"
#include "afm/face_model.hpp"
#include "core/progress.hpp"
#include "mpeg4/fap_frame.hpp"
#include "render/camera.hpp"
#include "render/mesh_renderer.hpp"

#include <filesystem>
#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace facedrive::render
{

struct PlayOptions
{
    int width = 640; // the head's panel
    int height = 640;
    // Anti-aliasing: `supersample` x the size averaged down (1: one sample per pixel), or with one sample
    // per pixel the edges smoothed afterwards (RenderOptions::smooth_edges).
    int supersample = 2;
    bool smooth_edges = false;
    afm::BlendOptions blend;
    // Side by side: the image shown left of the head for frame k at time k / frame rate (scaled to the
    // head's height). Empty: the head alone.
    std::function<cv::Mat(std::size_t frame, double time_s)> left_panel;
    ProgressCallback progress;
    // When set: a PNG of `contact_sheet_frames` evenly spaced frames, labelled with their numbers.
    std::filesystem::path contact_sheet;
    int contact_sheet_frames = 12;
    // Composing and encoding (left panel, side-by-side image, video encoder or PNG) on a second thread
    // beside blending and rendering; false: one thread, frame by frame (the same output).
    bool pipelined = true;
};

struct PlayReport
{
    std::size_t frames = 0;
    double frame_rate = 0.0;
    std::vector<int> missing_faps; // FAPs the stream sets that the model cannot show (reported once)
    double blend_seconds = 0.0;    // wall time in FapBlender (pose + apply)
    double render_seconds = 0.0;   // wall time in the renderer (upload + draw + read back)
    double write_seconds = 0.0;    // wall time composing and writing (beside rendering when pipelined)
    std::string codec;             // video output: the FourCC that opened
};

// True when `out` names a video file (.mp4, .avi, .mkv, .mov); otherwise it is a directory of frames.
[[nodiscard]] bool is_video_path(const std::filesystem::path& out);

// Renders every frame into `out` (MP4 written atomically, or DIR/frame_00000.png ... each atomically).
// Throws Error for an empty stream or unwritable output.
PlayReport play_fap_sequence(const afm::FaceModel& model, const mpeg4::FapSequence& sequence,
                             const std::filesystem::path& out, const PlayOptions& options = {});

// Bakes the stream into an animated glTF (afm::write_animated_glb) at its frame rate.
PlayReport export_fap_animation(const afm::FaceModel& model, const mpeg4::FapSequence& sequence,
                                const std::filesystem::path& out_glb, const afm::BlendOptions& blend = {});

// Gives the renderer (after set_mesh) the model's eye texture for its eyeball vertices, if it has one.
void set_model_eye_texture(MeshRenderer& renderer, const afm::FaceModel& model);

// The camera the player uses: frontal, framed on the feature points (x1.35) or else the whole mesh.
[[nodiscard]] Camera player_camera(const afm::FaceModel& model, int width, int height);

} // namespace facedrive::render

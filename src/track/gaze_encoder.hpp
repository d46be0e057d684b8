// Gaze as MPEG-4 FAPs 23-26 (yaw_l_eyeball, yaw_r_eyeball, pitch_l_eyeball, pitch_r_eyeball; AU = 1e-5 rad;
// MPEG4_FBA.md 0: yaw > 0 turns the gaze to the face's own left, about +Y; pitch > 0 turns it down, about +X)
// from the irises the iris locator found, with a simple 3D eye model in the Candide model frame: each
// eyeball is a sphere of radius k x eye width (corner to corner on the neutral face) whose centre lies a
// fixed fraction of the eye width behind the midpoint of the eye corners (GazeOptions). The frame's head
// pose (the FAP encoder's weak-perspective fit, with the head rotation FAPs 48-50 report:
// FapEncoder::last_head_pose) is removed by solving for the gaze in the head frame: the iris seen at u
// is s [R_head (c + r g)]_xy + t, so [R_head g]_xy = ((u - t)/s - [R_head c]_xy) / r, its z the visible
// root, g = R_head^T of that, and then yaw = atan2(g_x, g_z), pitch = asin(-g_y) (the player's eye
// rotation R_yaw R_pitch applied to +Z). Straight ahead is calibrated on the sequence: the eyeball centre's
// x, y are the median of those that a straight gaze would imply over the open-eyed frames (people look at
// the camera most of the time). Blinks: an eye the locator reports closed, or whose lid gap falls below a
// fraction of its median, or whose iris contrast (sclera beside the iris against the iris) falls below a
// fraction of its median (a lid the tracked shape did not follow), keeps the last gaze and is counted as
// held; so do both eyes when their gazes disagree by more than the eyes' vergence allows (one iris was
// mistaken for a lash line or shadow), and such frames are left out of the straight-ahead calibration.
#pragma once

#include "candide/fdp_map.hpp"
#include "candide/pose.hpp"
#include "mpeg4/fap_frame.hpp"
#include "track/iris_locator.hpp"

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <optional>
#include <span>

namespace facedrive::track
{

// Tuning constants (data/track/gaze.json; load_gaze_options).
struct GazeOptions
{
    float eyeball_radius_per_eye_width = 0.38f; // r = this x the neutral corner-to-corner eye width
    float closing_openness_ratio = 0.75f;       // lid gap below this x its median: blinking, hold the gaze
    float max_angle_rad = 0.8f;                 // angles are clamped to this
    bool conjugate = true; // both eyes open: both get the mean of their gazes (eyes move together)
    float closing_contrast_ratio = 0.5f;  // iris contrast below this x its median: lid over it, hold
    float max_vergence_rad = 0.14f;       // the two eyes' gazes differ more than this: one iris estimate is
                                          // wrong (the eyes turn together), both hold
    float closing_range_ratio = 0.8f;     // the opening's intensity range (IrisObservation::opening_range)
                                          // below this x its median: a lid over the eye, hold
    float lone_eye_contrast_ratio = 0.7f; // one eye closed: the other is used alone only if its iris contrast
                                          // is at least this x its median (people blink with both eyes;
                                          // the other lid is closing too)
    // The eyeball centre lies this x the eye width behind the tracked eye corners' midpoint (depth, model Z;
    // anatomical: data/track/gaze.json says where it comes from).
    float eyeball_depth_per_eye_width = 0.24f;
};

// Reads data/track/gaze.json (or `path`); throws Error naming the file for a bad entry.
[[nodiscard]] GazeOptions load_gaze_options(const std::filesystem::path& path = {});

// One eye's gaze in the head frame (radians), or nothing when the eye was closed.
struct EyeGaze
{
    double yaw_rad = 0;
    double pitch_rad = 0;
};

// Thread safety: one per stream (it keeps the last gaze for blinks).
class GazeEncoder
{
public:
    // `neutral_model`: the neutral face in the Candide model frame (FapEncoder::neutral_shape()).
    GazeEncoder(const candide::FdpMap& fdp_map, const Eigen::Matrix3Xf& neutral_model,
                const GazeOptions& options = {});

    // Straight ahead and the eyes' usual lid gap from a whole sequence (irises and the head pose of each
    // frame, index-aligned). Frames with a closed eye are skipped for that eye; without any open frame an
    // eye keeps the neutral face's iris point as straight ahead.
    void calibrate(std::span<const IrisPair> irises, std::span<const candide::Pose> poses);

    // The gaze of eye e (0: the face's left) from one observation, or nullopt when it is closed/blinking.
    [[nodiscard]] std::optional<EyeGaze> gaze(int e, const IrisObservation& iris,
                                              const candide::Pose& pose) const;
    // Both eyes' gazes, each as gaze(); when both are seen but disagree by more than max_vergence_rad
    // (binocular coordination: the eyes turn together, so one estimate is wrong), neither; when one is
    // closed, the other only if its iris contrast is near its usual (a blink closes both lids, and the
    // tracked shape may follow neither).
    [[nodiscard]] std::array<std::optional<EyeGaze>, 2> gazes(const IrisPair& irises,
                                                              const candide::Pose& pose) const;

    // Sets FAPs 23-26 (rounded AU) on `frame`; a closed eye, or one whose `hold` is set (e.g. next to a
    // blink), holds its last gaze (0 before the first open frame). Returns how many eyes held.
    int encode(const IrisPair& irises, const candide::Pose& pose, mpeg4::FapFrame& frame,
               std::array<bool, 2> hold = {false, false});

    // The eyeball centre (model frame) and radius (model units) of eye e, for drawing and tests.
    [[nodiscard]] const Eigen::Vector3d& eyeball_centre(int e) const noexcept
    {
        return centre_[static_cast<std::size_t>(e)];
    }
    [[nodiscard]] double eyeball_radius(int e) const noexcept { return radius_[static_cast<std::size_t>(e)]; }

private:
    [[nodiscard]] bool usable(int e, const IrisObservation& iris) const;
    [[nodiscard]] Eigen::Vector2d anchored_view(int e, const IrisObservation& iris, const candide::Pose& pose,
                                                const Eigen::Matrix3d& rotation) const;
    [[nodiscard]] bool vergence_ok(const EyeGaze& left, const EyeGaze& right) const;

    GazeOptions options_;
    std::array<Eigen::Vector3d, 2> centre_{};
    std::array<Eigen::Vector3d, 2> corners_mid_{}; // neutral midpoint of the eye corners (model frame)
    std::array<double, 2> radius_{};
    std::array<float, 2> median_openness_{0, 0};
    std::array<float, 2> median_contrast_{0, 0};
    std::array<float, 2> median_range_{0, 0};
    std::array<EyeGaze, 2> held_{};
};

} // namespace facedrive::track

// From tracked Candide-3 shapes to MPEG-4 FAPs (MPEG4_FBA.md sections 1-2; Ahlberg's Candide-3 report,
// section 6). Per frame: fit the 3D pose of Candide-3 (weak perspective) to the model's rigid vertices
// (those no animation unit moves), lift the tracked 2D shape back into the model frame with that pose
// removed, then every FAP whose feature point Candide carries and whose motion lies in the image plane is
// the displacement of that point from the neutral shape along the FAP's direction, divided by its FAPU.
// Head pitch, yaw and roll (FAPs 48-50) come from the pose itself. The face's own left is +X in the model
// frame, which is the image's right in a non-mirrored frame, so no mirroring is needed.
#pragma once

#include "candide/fdp_map.hpp"
#include "candide/model.hpp"
#include "candide/pose.hpp"
#include "mpeg4/fap_frame.hpp"
#include "track/one_euro_filter.hpp"

#include <Eigen/Core>
#include <bitset>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <vector>

namespace facedrive::track
{

struct FapEncoderOptions
{
    double frame_rate = 25.0;      // for the filter's time base
    bool head_rotation = true;     // send FAPs 48-50
    bool round_to_integers = true; // FAP values are integers in the standard and in .fap files
    // One Euro filter over the FAP values (off by default: files meant for analysis keep raw values).
    bool filter = false;
    OneEuroOptions filter_options{1.0, 0.02, 1.0}; // beta per FAP unit/s; data/track/fap_encoder.json
    // Head yaw (FAP 49) is read from a second rigid pose fit to Candide-3 with its depth (model Z) scaled by
    // this factor; pitch, roll, the lift and every other FAP keep Candide's own depth. The tracked nose
    // follows the person's sideways (a strong edge against the cheek), and people's faces are deeper than
    // Candide's, so at depth 1 the yaw reads too large. The default is the population figure of
    // data/candide/face_depth.json (candide::load_face_depth_scale), which the synthesised turned training
    // views use too; measured in docs/pose-benchmark.md. 1 (the bare struct's value) turns the second fit
    // off; load_fap_encoder_options() gives the data's figure.
    double yaw_depth_scale = 1.0;
};

// `--neutral auto`: the neutral estimated from a whole tracked sequence (set_neutral_from_sequence).
struct SequenceNeutralOptions
{
    // The mouth and jaw rest on the frames whose mouth opening is at most this percentile (talking people
    // close their mouth between syllables; a median would sit half-open).
    double closed_mouth_percentile = 10;
    std::size_t max_shape_fits = 60; // frames (evenly spread) whose shape-unit fits give the person's shape
};

// The encoder's tuning from the data: the FAP filter's from data/track/fap_encoder.json (or `path`), the
// yaw read-out's face depth from data/candide/face_depth.json; the rest as FapEncoderOptions{}. Throws Error
// naming the file when a value is missing, not a number or out of range.
[[nodiscard]] FapEncoderOptions load_fap_encoder_options(const std::filesystem::path& path = {});
// `--neutral auto`'s tuning from the same file.
[[nodiscard]] SequenceNeutralOptions load_sequence_neutral_options(const std::filesystem::path& path = {});

struct SequenceNeutralSummary
{
    std::size_t frames = 0;              // shapes the statistics used
    std::size_t closed_mouth_frames = 0; // of those, the mouth-closed set the mouth and jaw come from
    std::size_t mouth_vertices = 0;      // vertices taken from the mouth-closed set
};

// Thread safety: an encoder keeps per-stream state (neutral, filter); use one per stream.
class FapEncoder
{
public:
    // Neutral reference: the model's mean shape (as in the paper) until set_neutral() is called.
    FapEncoder(const candide::Model& model, const candide::FdpMap& fdp_map,
               const FapEncoderOptions& options = {});
    ~FapEncoder();
    FapEncoder(FapEncoder&&) noexcept;
    FapEncoder& operator=(FapEncoder&&) noexcept;

    // Uses a tracked frame (2 x 113 image points) as the neutral face: fits pose and shape units to it and
    // keeps the lifted shape as the reference; FAPUs and the neutral head pose are measured on it.
    void set_neutral(const Eigen::Matrix2Xf& shape_2d);

    // Estimates the person's relaxed face from a whole sequence of tracked frames (pass only good frames)
    // and uses it as the neutral. Shape units: per-unit median of fits to up to max_shape_fits frames.
    // Every frame is then lifted into the model frame with its pose removed, and the neutral is, per
    // vertex and coordinate, the median over all frames (eyelids, brows, cheeks, nose: the eyes are open
    // and the brows relaxed most of the time, blinks and raises are short), except for the mouth and jaw
    // vertices (those the model's jaw and lip FAP units move), which take the median over the frames whose
    // mouth opening (jaw drop + inner lip gap) is at most closed_mouth_percentile: a closed relaxed
    // mouth, so open_jaw is ~0 at rest and positive in speech. The head rotation is the per-axis median
    // (the person's habitual pose); FAPUs are measured on the result. Throws Error for an empty sequence.
    SequenceNeutralSummary set_neutral_from_sequence(std::span<const Eigen::Matrix2Xf> shapes,
                                                     const SequenceNeutralOptions& options = {});

    // Encodes one tracked frame. The mask has the observable FAPs (observable_faps()) and 48-50.
    [[nodiscard]] mpeg4::FapFrame encode(const Eigen::Matrix2Xf& shape_2d, int frame_number);

    // The FAPs this encoder computes from a 2D shape (motion in the image plane, feature point on Candide).
    [[nodiscard]] const std::bitset<mpeg4::fap_count>& observable_faps() const noexcept;
    [[nodiscard]] const mpeg4::FapuSet& fapu() const noexcept;
    [[nodiscard]] const candide::Pose& last_pose() const noexcept; // pose of the last encoded frame
    // The last frame's pose with the head rotation FAPs 48-50 report (the neutral's rotation composed with
    // them, so yaw from the deepened fit, FapEncoderOptions::yaw_depth_scale) in Candide's own frame;
    // last_pose() without head_rotation or at yaw_depth_scale 1. The gaze encoder removes this rotation.
    [[nodiscard]] const candide::Pose& last_head_pose() const noexcept;
    [[nodiscard]] const Eigen::Matrix3Xf& neutral_shape() const noexcept; // 3 x 113, model frame
    // The vertices the head pose is fitted to (no animation unit moves them, not on the outline).
    [[nodiscard]] const std::vector<int>& pose_vertices() const noexcept;

    // The tracked shape with the pose of `pose` removed, lifted into the model frame around `reference`
    // (the 3D shape whose projection the pose fit matched): reference + R^T [du, -dv, 0] / scale.
    [[nodiscard]] static Eigen::Matrix3Xf lift(const Eigen::Matrix2Xf& shape_2d, const candide::Pose& pose,
                                               const Eigen::Matrix3Xf& reference);
    // The same into `out` (resized when its size differs; then nothing is allocated).
    static void lift_into(const Eigen::Matrix2Xf& shape_2d, const candide::Pose& pose,
                          const Eigen::Matrix3Xf& reference, Eigen::Matrix3Xf& out);

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// The frame closest to a relaxed face (`--neutral auto`): Candide-3 (pose, shape units and its MPEG-4 FAP
// units) is fitted to every frame and the frame whose FAP-unit parameters are smallest wins (the face
// nearest Candide's neutral expression whatever the person's shape), with yaw penalised (0.1 rad counts as
// one unit) so the reference faces the camera; roll is in-plane and removed exactly, so it is free. Empty
// input gives nullopt.
[[nodiscard]] std::optional<std::size_t> choose_neutral_frame(const candide::Model& model,
                                                              const candide::FdpMap& fdp_map,
                                                              std::span<const Eigen::Matrix2Xf> shapes);

} // namespace facedrive::track

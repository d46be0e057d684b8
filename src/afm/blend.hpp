// Blending MPEG-4 FAP frames into face geometry: mesh = neutral + sum over FAPs of (value / reference
// value) * target (the paper's morph-target player; MPEG4_FBA.md 7.3), FAP 1 visemes (v1*b/63 +
// v2*(1-b/63)) and FAP 2 expressions (e1*i1/63 + e2*i2/63) through the model's FAP-vector definitions
// (MPEG4_FBA.md 1.3, 1.4), eyeball rotations (FAPs 23-26) about each eye centre and head rotation
// (48-50) about the pivot (FDP 7.1) as rigid transforms. Rotation axes and signs come from the mpeg4 FAP
// table (right-hand rule in the MPEG-4 face frame, MPEG4_FBA.md 0): pitch > 0 turns down (about +X), yaw
// > 0 turns to the face's left (about +Y), roll > 0 tips the top to the face's right (about +Z); the head
// is R = R_yaw * R_pitch * R_roll, an eye R = R_yaw * R_pitch.
#pragma once

#include "afm/face_model.hpp"
#include "mpeg4/fap_frame.hpp"

#include <Eigen/Geometry>
#include <bitset>
#include <cstdint>
#include <vector>

namespace facedrive::afm
{

// What one frame does to the model: a weight per morph target (index-aligned with FaceModel::targets) and
// three rigid rotations.
struct FramePose
{
    std::vector<float> weights;
    Eigen::Quaternionf head_rotation = Eigen::Quaternionf::Identity();      // about FaceModel::head_pivot
    Eigen::Quaternionf left_eye_rotation = Eigen::Quaternionf::Identity();  // about left_eye.centre
    Eigen::Quaternionf right_eye_rotation = Eigen::Quaternionf::Identity(); // about right_eye.centre
};

struct BlendOptions
{
    // Xface's adjustFAPs (MPEG4_FBA.md 1.2): when a frame sets only one FAP of an inner/outer lip pair
    // (4<->51 ... 11<->58, 12->59, 13->60), use its value for the other too.
    bool fill_lip_pairs = true;
};

class FapBlender
{
public:
    // Keeps a reference to `model` (which must outlive the blender) and packs each target's nonzero
    // displacements into contiguous runs.
    explicit FapBlender(const FaceModel& model, BlendOptions options = {});

    // The pose for a frame. FAPs with a nonzero value that the model cannot show (no target, no rig) are
    // collected in missing_faps(). Reuses `pose`'s storage: after the first frame nothing is allocated.
    void pose(const mpeg4::FapFrame& frame, FramePose& pose);
    [[nodiscard]] FramePose pose(const mpeg4::FapFrame& frame);

    // Geometry for a pose: only targets with a nonzero weight are visited. `positions` (and `normals`, if
    // given and the model has normals) are resized only when their size is wrong, so reusing them does not
    // allocate. Normals are renormalised where a target moves them (the rest keep the neutral's unit
    // normals). Thread-safe (const, no scratch).
    void apply(const FramePose& pose, Eigen::Matrix3Xf& positions, Eigen::Matrix3Xf* normals = nullptr) const;
    // apply() without the head rotation, which head_transform() gives instead as a rigid transform (for a
    // renderer that applies it as a model matrix rather than turning every vertex on the processor):
    // head_transform(pose) * apply_local(pose) == apply(pose).
    void apply_local(const FramePose& pose, Eigen::Matrix3Xf& positions,
                     Eigen::Matrix3Xf* normals = nullptr) const;
    [[nodiscard]] Eigen::Affine3f head_transform(const FramePose& pose) const;

    // FAP numbers seen with a nonzero value that this model has no target or rig for, sorted.
    [[nodiscard]] std::vector<int> missing_faps() const;

    [[nodiscard]] const FaceModel& model() const noexcept { return model_; }

private:
    struct Run // a contiguous stretch of floats of one target: dst[first + i] += w * pool[offset + i]
    {
        std::uint32_t first = 0;  // float index into the 3 x V position (or normal) array
        std::uint32_t count = 0;  // floats
        std::uint32_t offset = 0; // into position_pool_ / normal_pool_
    };
    struct PackedTarget
    {
        std::uint32_t first_run = 0, run_count = 0;
    };
    void rigid(const Eigen::Quaternionf& q, const Eigen::Vector3f& centre,
               const std::vector<std::uint32_t>* only, Eigen::Matrix3Xf& positions,
               Eigen::Matrix3Xf* normals) const;

    const FaceModel& model_;
    BlendOptions options_;
    // FAP number -> index of the target for positive / negative values (its own direction's, else the other
    // direction's; -1: none).
    std::vector<int> target_of_fap_;
    std::vector<int> negative_target_of_fap_;
    std::vector<Run> runs_;
    std::vector<PackedTarget> packed_;
    std::vector<float> position_pool_;
    std::vector<float> normal_pool_; // same runs; empty when the model has no normal deltas
    // The union of all runs as merged float ranges [first, first + count): the only normals a pose can
    // change, so the only ones renormalised (all of them when the neutral normals are not unit length).
    std::vector<Run> moved_ranges_;
    bool neutral_normals_unit_ = true;
    std::bitset<mpeg4::fap_count + 1> missing_; // by FAP number (a set bit allocates nothing per frame)
    std::vector<double> values_;                // scratch: effective FAP values, index = FAP number
};

// The head rotation of FAPs 48-50 (values in AU, 1e-5 rad) in the face frame, composed in the standard's
// order (mpeg4::head_rotation, which rigid_rotations() in playback_rules.hpp also follows).
[[nodiscard]] Eigen::Quaternionf head_rotation(double pitch_au, double yaw_au, double roll_au);

// The reference blend: every target, every vertex, no packing (for tests and the benchmark's baseline).
void blend_all_targets(const FaceModel& model, const FramePose& pose, Eigen::Matrix3Xf& positions);

} // namespace facedrive::afm

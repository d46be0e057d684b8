// A face model with a FAP performance baked into one glTF 2.0 animation that Blender and three.js play as
// they are: a LINEAR sampler per channel with keyframes at k / frame rate, the morph weights of the mesh
// node (one weight per FAP target per frame, MPEG4_FBA.md 7.3) and, through a skin, the rotations of a
// "head" joint at the pivot (FDP 7.1) and of one joint per eyeball at its centre. Every vertex is bound
// with weight 1 to its eye joint or to the head joint, so skinning reproduces FapBlender's rigid
// transforms exactly (eye rotation about its centre, then head rotation about the pivot).
#pragma once

#include "afm/blend.hpp"
#include "afm/face_model.hpp"

#include <filesystem>
#include <vector>

namespace facedrive::afm
{

struct FaceAnimation
{
    double frame_rate = 25.0;
    std::vector<FramePose> poses; // one per frame, weights index-aligned with the model's targets
};

// Writes atomically; the file is a valid AFM too (read_face_model_glb reads its model).
void write_animated_glb(const std::filesystem::path& path, const FaceModel& model,
                        const FaceAnimation& animation);

struct AnimatedFaceModel
{
    FaceModel model;
    FaceAnimation animation;
};

// Reads a file written by write_animated_glb (model, frame rate from the keyframe times, and every pose).
[[nodiscard]] AnimatedFaceModel read_animated_glb(const std::filesystem::path& path);

} // namespace facedrive::afm

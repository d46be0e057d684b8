// The rules of FAP playback beyond "weight = value / reference value": which inner/outer lip FAP fills in
// for the other, and which rotation FAPs turn which rigid part in which order. afm::FapBlender follows
// them, and write_face_model_glb writes them into every AFM (meshes[0].extras.facedrive.playback) so that
// other players, such as the web player in web/, follow the same rules read from the file instead of a
// copy of these tables (docs/afm-format.md "Playback").
#pragma once

#include <array>
#include <span>

namespace facedrive::afm
{

// When a frame sets FAP `from` but not FAP `to`, `to` takes `from`'s value (Xface's adjustFAPs,
// MPEG4_FBA.md 1.2; BlendOptions::fill_lip_pairs): inner <-> outer lip for 4..11 <-> 51..58, and only
// inner -> outer for 12 -> 59, 13 -> 60.
struct LipPairFill
{
    int from_fap = 0;
    int to_fap = 0;
};
[[nodiscard]] std::span<const LipPairFill> lip_pair_fills();

// A rigid part turned by rotation FAPs: R = R(faps[0]) * R(faps[1]) * ..., each R(f) the rotation by
// value * 1e-5 rad (the AU) about FAP f's axis in the mpeg4 FAP table. The head turns every vertex about
// FaceModel::head_pivot, an eye its EyeRig vertices about the eye centre; order: morph, eyes, head.
enum class RigidPart
{
    Head,
    LeftEye,
    RightEye
};
struct RigidRotation
{
    RigidPart part = RigidPart::Head;
    const char* name = "";     // "head", "left_eye", "right_eye"
    std::array<int, 3> faps{}; // FAP numbers in product order; 0 ends a shorter list
};
[[nodiscard]] std::span<const RigidRotation, 3> rigid_rotations();

} // namespace facedrive::afm

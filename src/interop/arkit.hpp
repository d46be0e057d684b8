// The 52 ARKit face blendshapes (Apple's ARFaceAnchor.BlendShapeLocation; MPEG4_FBA.md 7.1) and one frame
// of ARKit face data: 52 weights in 0..1 plus the head and eye angles that Live Link Face records. Shape
// index k is the k-th blendshape column of a Live Link Face CSV (that app's order, e.g. jawRight before
// jawLeft). Left/Right are the subject's own, as in MPEG-4.
#pragma once

#include <array>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace facedrive::interop
{

inline constexpr int arkit_shape_count = 52;

// Apple's spelling ("eyeBlinkLeft"), index-aligned with ArkitFrame::weights.
[[nodiscard]] std::span<const std::string_view, arkit_shape_count> arkit_shape_names();

// The Live Link Face column spelling: the Apple name with a capital first letter ("EyeBlinkLeft").
[[nodiscard]] std::string live_link_name(std::string_view apple_name);

// The shape index of a name in any of the three spellings in use (Apple "eyeBlinkLeft", Unity / Live Link
// "EyeBlinkLeft", ARKit's raw keys "eyeBlink_L"), case-insensitively; nullopt when it is not one of the 52.
[[nodiscard]] std::optional<int> find_arkit_shape(std::string_view name);

// Head and eye angles in radians as Live Link Face writes them (HeadYaw, HeadPitch, HeadRoll, LeftEyeYaw,
// ..., RightEyeRoll: that order). Signs (measured on the shared Live Link take for the eyes, where
// LeftEyeYaw follows eyeLookInLeft and the pitch follows eyeLookDown): yaw > 0 turns toward the subject's
// right, pitch > 0 turns down. The head is assumed to follow the eyes' convention (unverified: the shared
// take has head tracking off).
enum class PoseChannel
{
    HeadYaw,
    HeadPitch,
    HeadRoll,
    LeftEyeYaw,
    LeftEyePitch,
    LeftEyeRoll,
    RightEyeYaw,
    RightEyePitch,
    RightEyeRoll
};
inline constexpr int pose_channel_count = 9;

// "HeadYaw", ... in Live Link's spelling, index = PoseChannel.
[[nodiscard]] std::span<const std::string_view, pose_channel_count> pose_channel_names();

// Case-insensitive; nullopt when unknown.
[[nodiscard]] std::optional<PoseChannel> find_pose_channel(std::string_view name);

struct ArkitFrame
{
    std::array<float, arkit_shape_count> weights{}; // 0..1, index = arkit_shape_names()
    std::array<float, pose_channel_count> pose{};   // radians, index = PoseChannel
    bool has_head_pose = false;                     // the stream carries head angles
    bool has_eye_pose = false;                      // the stream carries eye angles

    [[nodiscard]] float angle(PoseChannel c) const { return pose[static_cast<std::size_t>(c)]; }
    bool operator==(const ArkitFrame&) const = default;
};

} // namespace facedrive::interop

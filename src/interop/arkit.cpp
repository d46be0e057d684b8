#include "interop/arkit.hpp"

#include <algorithm>
#include <cctype>

namespace facedrive::interop
{
namespace
{
// Live Link Face's column order (the shared take's header).
constexpr std::array<std::string_view, arkit_shape_count> shape_names = {"eyeBlinkLeft",
                                                                         "eyeLookDownLeft",
                                                                         "eyeLookInLeft",
                                                                         "eyeLookOutLeft",
                                                                         "eyeLookUpLeft",
                                                                         "eyeSquintLeft",
                                                                         "eyeWideLeft",
                                                                         "eyeBlinkRight",
                                                                         "eyeLookDownRight",
                                                                         "eyeLookInRight",
                                                                         "eyeLookOutRight",
                                                                         "eyeLookUpRight",
                                                                         "eyeSquintRight",
                                                                         "eyeWideRight",
                                                                         "jawForward",
                                                                         "jawRight",
                                                                         "jawLeft",
                                                                         "jawOpen",
                                                                         "mouthClose",
                                                                         "mouthFunnel",
                                                                         "mouthPucker",
                                                                         "mouthRight",
                                                                         "mouthLeft",
                                                                         "mouthSmileLeft",
                                                                         "mouthSmileRight",
                                                                         "mouthFrownLeft",
                                                                         "mouthFrownRight",
                                                                         "mouthDimpleLeft",
                                                                         "mouthDimpleRight",
                                                                         "mouthStretchLeft",
                                                                         "mouthStretchRight",
                                                                         "mouthRollLower",
                                                                         "mouthRollUpper",
                                                                         "mouthShrugLower",
                                                                         "mouthShrugUpper",
                                                                         "mouthPressLeft",
                                                                         "mouthPressRight",
                                                                         "mouthLowerDownLeft",
                                                                         "mouthLowerDownRight",
                                                                         "mouthUpperUpLeft",
                                                                         "mouthUpperUpRight",
                                                                         "browDownLeft",
                                                                         "browDownRight",
                                                                         "browInnerUp",
                                                                         "browOuterUpLeft",
                                                                         "browOuterUpRight",
                                                                         "cheekPuff",
                                                                         "cheekSquintLeft",
                                                                         "cheekSquintRight",
                                                                         "noseSneerLeft",
                                                                         "noseSneerRight",
                                                                         "tongueOut"};

constexpr std::array<std::string_view, pose_channel_count> pose_names = {
    "HeadYaw",     "HeadPitch",   "HeadRoll",      "LeftEyeYaw",  "LeftEyePitch",
    "LeftEyeRoll", "RightEyeYaw", "RightEyePitch", "RightEyeRoll"};

std::string lower(std::string_view s)
{
    std::string out(s);
    std::transform(out.begin(), out.end(), out.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return out;
}

// "eyeBlink_L" -> "eyeblinkleft": lower case with the raw keys' side suffixes spelled out.
std::string canonical(std::string_view name)
{
    std::string s = lower(name);
    if (s.size() > 2 && s[s.size() - 2] == '_' && (s.back() == 'l' || s.back() == 'r'))
    {
        s = s.substr(0, s.size() - 2) + (s.back() == 'l' ? "left" : "right");
    }
    return s;
}
} // namespace

std::span<const std::string_view, arkit_shape_count> arkit_shape_names()
{
    return shape_names;
}

std::string live_link_name(std::string_view apple_name)
{
    std::string out(apple_name);
    if (!out.empty())
    {
        out[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(out[0])));
    }
    return out;
}

std::optional<int> find_arkit_shape(std::string_view name)
{
    const std::string key = canonical(name);
    for (int i = 0; i < arkit_shape_count; ++i)
    {
        if (lower(shape_names[static_cast<std::size_t>(i)]) == key)
        {
            return i;
        }
    }
    return std::nullopt;
}

std::span<const std::string_view, pose_channel_count> pose_channel_names()
{
    return pose_names;
}

std::optional<PoseChannel> find_pose_channel(std::string_view name)
{
    const std::string key = lower(name);
    for (int i = 0; i < pose_channel_count; ++i)
    {
        if (lower(pose_names[static_cast<std::size_t>(i)]) == key)
        {
            return static_cast<PoseChannel>(i);
        }
    }
    return std::nullopt;
}

} // namespace facedrive::interop

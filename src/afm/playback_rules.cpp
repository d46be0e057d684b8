#include "afm/playback_rules.hpp"

namespace facedrive::afm
{

std::span<const LipPairFill> lip_pair_fills()
{
    static constexpr LipPairFill fills[] = {{4, 51},  {51, 4},  {5, 52},  {52, 5},  {6, 53},  {53, 6},
                                            {7, 54},  {54, 7},  {8, 55},  {55, 8},  {9, 56},  {56, 9},
                                            {10, 57}, {57, 10}, {11, 58}, {58, 11}, {12, 59}, {13, 60}};
    return fills;
}

std::span<const RigidRotation, 3> rigid_rotations()
{
    // Head: R_yaw * R_pitch * R_roll; eye: R_yaw * R_pitch (docs/afm-format.md).
    static constexpr RigidRotation rotations[] = {{RigidPart::Head, "head", {49, 48, 50}},
                                                  {RigidPart::LeftEye, "left_eye", {23, 25, 0}},
                                                  {RigidPart::RightEye, "right_eye", {24, 26, 0}}};
    return std::span<const RigidRotation, 3>(rotations);
}

} // namespace facedrive::afm

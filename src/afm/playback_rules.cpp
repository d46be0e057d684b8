#include "afm/playback_rules.hpp"

#include "mpeg4/rotation_faps.hpp"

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
    // The orders are the standard's (mpeg4/rotation_faps.hpp; docs/afm-format.md).
    static constexpr RigidRotation rotations[] = {
        {RigidPart::Head, "head", mpeg4::head_rotation_order},
        {RigidPart::LeftEye, "left_eye", mpeg4::left_eye_rotation_order},
        {RigidPart::RightEye, "right_eye", mpeg4::right_eye_rotation_order}};
    return std::span<const RigidRotation, 3>(rotations);
}

} // namespace facedrive::afm

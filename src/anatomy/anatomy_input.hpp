// What the anatomy module needs of a head: its positions and triangles in the MPEG-4 face frame
// (MPEG4_FBA.md section 0: +X the face's left, +Y up, +Z gaze), its feature points (FDPs) in that frame and
// the vertex sets of its anatomical parts (head_description.hpp canonical names). Built from a
// head::HeadDescription, or by hand in tests.
#pragma once

#include "head/head_description.hpp"
#include "head/mesh.hpp"
#include "mpeg4/fapu.hpp"

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace facedrive::anatomy
{

struct AnatomyInput
{
    Eigen::Matrix3Xd positions; // 3 x V, face frame, model units
    Eigen::Matrix<std::uint32_t, 3, Eigen::Dynamic> triangles;
    mpeg4::FdpPositions fdps;        // face frame
    std::vector<std::uint32_t> skin; // simulated surface (all sets below: sorted, unique)
    std::vector<std::uint32_t> upper_teeth, lower_teeth, tongue, left_eyeball, right_eyeball, eyelashes;
};

// Positions mapped through description.frame; parts from the description ("skin" missing: every vertex in
// no other set). Throws Error when the skin is empty.
[[nodiscard]] AnatomyInput anatomy_input(const head::HeadDescription& description, const head::Mesh& mesh);

} // namespace facedrive::anatomy

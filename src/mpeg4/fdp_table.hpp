// The 84 MPEG-4 feature points (FDP groups 2-11, MPEG4_FBA.md section 3): name "group.index",
// description, and the left/right mirror partner. Points are named by their "group.index" string
// everywhere in facedrive; this table resolves and validates those names.
#pragma once

#include <optional>
#include <span>
#include <string_view>

namespace facedrive::mpeg4
{

enum class FaceSide
{
    Middle,
    Left, // the face's own left (+X; the right side of a non-mirrored frontal image)
    Right
};

struct FdpInfo
{
    std::string_view name; // "2.1"
    std::string_view description;
    FaceSide side = FaceSide::Middle;
    std::string_view mirror; // partner "group.index", empty for midline points
};

[[nodiscard]] std::span<const FdpInfo> fdp_table();           // all 84, in group/index order
[[nodiscard]] const FdpInfo* find_fdp(std::string_view name); // nullptr when not a feature point

} // namespace facedrive::mpeg4

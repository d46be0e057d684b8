// Position keys: vertices at the same place (duplicates along UV and normal seams) get the same key, so
// code that must treat them as one point (welding skin nodes, matching edges across a seam) agrees on what
// "the same place" means: positions rounded to 1e-7 of the mesh's bounding-box diagonal.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

namespace facedrive::anatomy::detail
{

using PositionKey = std::array<std::int64_t, 3>;

// One key per column of `positions`.
[[nodiscard]] std::vector<PositionKey> position_keys(const Eigen::Matrix3Xd& positions);

} // namespace facedrive::anatomy::detail

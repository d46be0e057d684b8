// Landmark point files in the .pts format of the iBUG-300W / IMM / Cootes markups:
//   version: 1
//   n_points: N
//   {
//   x y        (N lines, image pixels, origin top-left)
//   }
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <iosfwd>

namespace facedrive
{

// Reads the points as a 2xN matrix; throws Error naming file and line on any format problem.
[[nodiscard]] Eigen::Matrix2Xf read_pts(const std::filesystem::path& file);
// The same from a stream; `source` names it in errors.
[[nodiscard]] Eigen::Matrix2Xf read_pts(std::istream& in, const std::filesystem::path& source);

// Writes a .pts file atomically.
void write_pts(const std::filesystem::path& file, const Eigen::Matrix2Xf& points);

} // namespace facedrive

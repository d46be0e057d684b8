// How much deeper a human face is than Candide-3 (model Z), one population figure kept in
// data/candide/face_depth.json: the synthesised turned training views and the head-yaw read-out both turn
// a fitted Candide-3 out of the image plane, and Candide's face is flatter than people's (its nose tip stands
// 0.34 outer-eye-corner distances in front of the outer eye corners, the scanned heads' 0.52-0.54), so a
// turn of Candide by some angle looks like a smaller turn of a real head.
#pragma once

#include "candide/model.hpp"

#include <filesystem>

namespace facedrive::candide
{

// The factor from data/candide/face_depth.json (or `path`): "depth_scale", a number in [0.5, 3]. Throws
// Error naming the file when it is missing or out of range.
[[nodiscard]] double load_face_depth_scale(const std::filesystem::path& path = {});

// `model` with its depth (the base vertices' and shape units' Z) scaled by `scale`; the animation units keep
// theirs (an expression's depth is not the face's).
[[nodiscard]] Model deepened(const Model& model, double scale);

} // namespace facedrive::candide

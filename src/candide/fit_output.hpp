// Writing a Candide-3 landmark fit for people and programs: a JSON report (parameters by unit name, the
// 113 fitted vertices in 2D and 3D, every carried MPEG-4 feature point, the residual) and an overlay image.
// Both are written atomically.
#pragma once

#include "candide/fdp_map.hpp"
#include "candide/fit.hpp"
#include "candide/landmark_scheme.hpp"
#include "candide/model.hpp"
#include "candide/overlay.hpp"

#include <filesystem>

namespace facedrive::candide
{

void write_fit_json(const std::filesystem::path& path, const Model& model, const FdpMap& fdp_map,
                    const LandmarkScheme& scheme, const FitResult& result);

// Reads `image_path` (any format OpenCV reads), draws draw_fit_overlay on it and writes `out_path`.
void write_fit_overlay(const std::filesystem::path& out_path, const std::filesystem::path& image_path,
                       const Model& model, const LandmarkScheme& scheme, const Eigen::Matrix2Xf& landmarks,
                       const FitResult& result, const OverlayOptions& options = {});

} // namespace facedrive::candide

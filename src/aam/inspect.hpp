// Pictures of a trained AAM for a person to look at (`facedrive inspect`): per level the mean appearance
// A0, every shape mode at -3 / +3 standard deviations drawn as wireframes over the mean, and the first
// appearance modes as A0 -/+ 3 sigma A_i. Written as PNG files (atomically).
#pragma once

#include "aam/model.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace facedrive::aam
{

struct InspectOptions
{
    int appearance_modes = 5; // first appearance modes drawn per level
    int zoom = 3;             // pixel magnification of the (small) reference frames
};

// Writes the PNGs into `dir` (created if needed) and returns their paths.
std::vector<std::filesystem::path> write_inspection(const AamModel& model, const std::filesystem::path& dir,
                                                    const InspectOptions& options = {});

// A human-readable summary: training settings, sizes and retained variance per level.
[[nodiscard]] std::string describe_model(const AamModel& model);

} // namespace facedrive::aam

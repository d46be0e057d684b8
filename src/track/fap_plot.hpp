// A picture of a FAP stream a person can read at a glance: one panel per FAP group (jaw and inner lips, outer
// lips, eyes, gaze (eyeball yaw and pitch, FAPs 23-26, an angle scale of their own), eyebrows, head rotation,
// then cheeks/nose/tongue/ears when chosen), each FAP a coloured curve
// over time in seconds with a zero line, the value range and a legend naming the FAP. Frames where a FAP is
// masked out leave a gap in its curve.
#pragma once

#include "mpeg4/fap_frame.hpp"

#include <filesystem>
#include <opencv2/core.hpp>
#include <vector>

namespace facedrive::track
{

struct FapPlotOptions
{
    std::vector<mpeg4::FapId> faps; // empty: every low-level FAP (3-68) the sequence sends
    int width_px = 1400;
    int min_panel_height_px = 180;
};

// Draws the plot (8-bit BGR). Throws Error when a chosen FAP is not 3..68 or nothing is left to draw.
[[nodiscard]] cv::Mat render_fap_plot(const mpeg4::FapSequence& sequence, const FapPlotOptions& options = {});

// render_fap_plot written atomically as PNG (or any format OpenCV writes by extension).
void write_fap_plot(const std::filesystem::path& path, const mpeg4::FapSequence& sequence,
                    const FapPlotOptions& options = {});

} // namespace facedrive::track

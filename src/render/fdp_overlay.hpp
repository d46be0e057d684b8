// Drawing MPEG-4 feature points and their "group.index" labels over a rendering, for checking a head
// description by eye (points hidden behind the surface are drawn hollow).
#pragma once

#include "mpeg4/fapu.hpp"
#include "render/camera.hpp"

#include <map>
#include <opencv2/core.hpp>
#include <string>

namespace facedrive::render
{

struct FdpOverlayOptions
{
    bool labels = true;
    int radius_px = 3;
    double font_scale = 0.35;
    const cv::Mat* depth = nullptr; // CV_32FC1 from RenderBuffers: hidden points drawn hollow when given
};

// `points` in world (render) coordinates, drawn in place on `image_bgr` (CV_8UC3, size the camera saw).
// Colours by FDP group.
void draw_fdps(cv::Mat& image_bgr, const Camera& camera, const mpeg4::FdpPositions& points,
               const FdpOverlayOptions& options = {});

} // namespace facedrive::render

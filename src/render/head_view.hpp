// A picture of a head from its description: the mesh in the MPEG-4 face frame seen frontally (framed on
// the feature points when there are any, else on the whole mesh), optionally with the FDPs and labels.
#pragma once

#include "head/head_description.hpp"
#include "head/mesh.hpp"

#include <opencv2/core.hpp>

namespace facedrive::render
{

struct HeadViewOptions
{
    int width = 800;
    int height = 800;
    bool show_fdp = false;
    bool labels = true;
    float yaw_rad = 0.f; // turn the head about +Y (positive: toward the face's left) for a three-quarter view
};

// BGR 8-bit. Throws Error when the description does not fit the mesh.
[[nodiscard]] cv::Mat render_head_view(const head::HeadDescription& description, const head::Mesh& mesh,
                                       const HeadViewOptions& options = {});

} // namespace facedrive::render

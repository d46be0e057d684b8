// A per-vertex scalar (e.g. displacement magnitude) drawn as a colour map on a shaded render of a mesh:
// each covered pixel takes the mean value of its triangle's vertices (triangle-id buffer, so occlusion is
// the renderer's), mapped through JET with a caller-given full-scale value so that several pictures share
// one scale, and modulated by the grey render's shading.
#pragma once

#include "head/mesh.hpp"
#include "render/mesh_renderer.hpp"

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace facedrive::render
{

// `value`: one entry per mesh vertex; `full_scale` <= 0: the largest value. Returns BGR, the render's size.
[[nodiscard]] cv::Mat heat_overlay(const RenderBuffers& shaded, const head::Mesh& mesh,
                                   const Eigen::VectorXf& value, float full_scale);

} // namespace facedrive::render

// Lifting image points onto a rendered mesh: the triangle-id buffer says which triangle a pixel shows, the
// camera ray through the (sub-pixel) point is intersected with that triangle (Moller-Trumbore) to get exact
// barycentric weights; the depth buffer is the fallback when the ray misses the triangle by a hair.
#pragma once

#include "head/mesh.hpp"
#include "render/camera.hpp"
#include "render/mesh_renderer.hpp"

#include <Eigen/Core>
#include <optional>
#include <vector>

namespace facedrive::render
{

struct SurfaceHit
{
    std::uint32_t triangle = 0;
    Eigen::Vector3d barycentric = Eigen::Vector3d(1, 0, 0);
    Eigen::Vector3f position = Eigen::Vector3f::Zero(); // world (model) coordinates
    std::uint32_t nearest_vertex = 0;                   // the triangle corner closest to the hit
    float offset_px = 0;                                // how far the used pixel was from the query point
};

// The surface point seen at pixel (x, y) (sub-pixel; pixel centres at .5). When that pixel shows the
// background, the nearest mesh pixel within `search_radius_px` is used. nullopt when none.
[[nodiscard]] std::optional<SurfaceHit> lift_point(const Eigen::Vector2f& pixel, const RenderBuffers& buffers,
                                                   const Camera& camera, const head::Mesh& mesh,
                                                   int search_radius_px = 4);

// lift_point for each column of `pixels` (2 x N).
[[nodiscard]] std::vector<std::optional<SurfaceHit>> lift_points(const Eigen::Matrix2Xf& pixels,
                                                                 const RenderBuffers& buffers,
                                                                 const Camera& camera, const head::Mesh& mesh,
                                                                 int search_radius_px = 4);

} // namespace facedrive::render

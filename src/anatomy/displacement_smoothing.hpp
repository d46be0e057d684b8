// Surface smoothing of a morph target's displacement field, applied after synthesis.
// Why: on dense scanned meshes a few neighbouring vertices of a converged equilibrium still differ sharply
// where the skin creases (sliver triangles at the lip slit and the eyelids); a few relaxed Laplacian steps
// on the mesh's vertex graph soften those creases. The field is then rescaled so that the FAP's feature point
// again moves by the target's reference value along the FAP direction.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace facedrive::anatomy
{

// Vertex adjacency of a triangle mesh in compressed rows (built once, shared by all targets).
struct VertexGraph
{
    std::vector<std::uint32_t> offsets;    // V + 1 entries
    std::vector<std::uint32_t> neighbours; // unique neighbours of vertex v at offsets[v]..offsets[v+1]
};

[[nodiscard]] VertexGraph vertex_graph(const Eigen::Matrix<std::uint32_t, 3, Eigen::Dynamic>& triangles,
                                       std::size_t vertex_count);

// `iterations` steps of d <- (1 - w) d + w * mean(neighbours' d), in place (w = 0.5). Vertices without
// neighbours keep their displacement.
void smooth_displacements(const VertexGraph& graph, int iterations, Eigen::Matrix3Xf& deltas);

} // namespace facedrive::anatomy

// Geometry on head::Mesh that every head-side module needs: area-weighted vertex normals, bounds, part
// lookup, connected components and rigid/affine transforms of the positions.
#pragma once

#include "head/mesh.hpp"

#include <Eigen/Geometry>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

namespace facedrive::head
{

// Vertex normals: the sum of incident triangle normals weighted by triangle area (un-normalised cross
// products), normalised. Vertices on no triangle get (0, 0, 1). Writes 3 x V into `normals`.
void compute_normals(const Eigen::Matrix3Xf& positions,
                     const Eigen::Matrix<std::uint32_t, 3, Eigen::Dynamic>& triangles,
                     Eigen::Matrix3Xf& normals);
void compute_normals(Mesh& mesh);

[[nodiscard]] Eigen::AlignedBox3f bounds(const Eigen::Matrix3Xf& positions);
[[nodiscard]] Eigen::AlignedBox3f bounds(const Mesh& mesh, std::span<const std::uint32_t> vertices);

// The part with this exact name, or nullptr.
[[nodiscard]] const MeshPart* find_part(const Mesh& mesh, std::string_view name);

// Vertex sets of the connected components (through shared triangle vertices) of the triangles given
// (all triangles when empty), largest first; each set sorted.
[[nodiscard]] std::vector<std::vector<std::uint32_t>>
connected_components(const Mesh& mesh, std::span<const std::uint32_t> triangles = {});

// Rebuilds MeshPart::vertices from MeshPart::triangles (sorted, unique).
void update_part_vertices(Mesh& mesh);

// positions <- linear * positions + offset, normals rotated (inverse transpose) and renormalised.
void transform_mesh(Mesh& mesh, const Eigen::Matrix3f& linear, const Eigen::Vector3f& offset);

// Point on triangle `triangle` at barycentric (w0, w1, w2) (w0 + w1 + w2 = 1).
[[nodiscard]] Eigen::Vector3f surface_point(const Eigen::Matrix3Xf& positions,
                                            const Eigen::Matrix<std::uint32_t, 3, Eigen::Dynamic>& triangles,
                                            std::uint32_t triangle, const Eigen::Vector3f& barycentric);

} // namespace facedrive::head

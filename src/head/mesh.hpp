// The one triangle-mesh type every head-side module shares: positions, normals, UVs, triangles and named
// parts (OBJ groups / glTF meshes), plus an optional diffuse texture path. Quads are split on load.
// UVs are per vertex: where an OBJ vertex has several texture coordinates (a UV seam) the first one is kept,
// so vertex indices stay those of the file (head descriptions and landmark lists refer to them).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace facedrive::head
{

// A named subset of a mesh (an OBJ group or object, a glTF mesh/primitive): its triangles and vertices.
struct MeshPart
{
    std::string name;
    std::vector<std::uint32_t> triangles; // indices into Mesh::triangles columns
    std::vector<std::uint32_t> vertices;  // sorted, unique indices into Mesh::positions columns
    std::string material;                 // OBJ usemtl / glTF material name ("" when none)
    Eigen::Vector3f diffuse_color =
        Eigen::Vector3f::Constant(0.7f); // linear RGB 0..1 (OBJ Kd, glTF base colour)
};

struct Mesh
{
    Eigen::Matrix3Xf positions; // 3 x V, model units
    Eigen::Matrix3Xf normals;   // 3 x V (empty: not computed yet)
    Eigen::Matrix2Xf uvs;       // 2 x V (empty: none); v = 0 at the image bottom
    Eigen::Matrix<std::uint32_t, 3, Eigen::Dynamic> triangles; // 3 x T, counter-clockwise seen from outside
    std::vector<MeshPart> parts;
    std::filesystem::path diffuse_texture; // empty: none
    // Encoded image bytes (PNG/JPEG) of a texture embedded in a GLB; used when diffuse_texture is empty.
    std::vector<std::uint8_t> embedded_texture;

    [[nodiscard]] std::size_t vertex_count() const noexcept
    {
        return static_cast<std::size_t>(positions.cols());
    }
    [[nodiscard]] std::size_t triangle_count() const noexcept
    {
        return static_cast<std::size_t>(triangles.cols());
    }
};

} // namespace facedrive::head

// Reading head meshes into head::Mesh: Wavefront OBJ (v/vt/vn, triangles, quads and larger polygons
// fan-split, g/o/usemtl -> MeshPart, mtllib Kd and map_Kd) and glTF 2.0 (.gltf / .glb, all triangle
// primitives of the default scene with their node transforms, baseColorTexture when present).
// Every loaded mesh is validated (validate_mesh) and has normals (from the file or computed).
#pragma once

#include "head/mesh.hpp"

#include <cstdint>
#include <filesystem>
#include <span>
#include <string_view>

namespace facedrive::head
{

struct MeshLoadOptions
{
    bool compute_missing_normals = true; // area-weighted vertex normals when the file has none
    bool keep_file_normals = true;       // false: always recompute
};

// By extension (.obj, .gltf, .glb; case-insensitive). Throws Error naming the file on a missing file, an
// unknown extension, a parse error ("FILE:LINE: ..."), an out-of-range index or a non-finite coordinate.
[[nodiscard]] Mesh load_mesh(const std::filesystem::path& path, const MeshLoadOptions& options = {});
[[nodiscard]] Mesh load_obj(const std::filesystem::path& path, const MeshLoadOptions& options = {});
[[nodiscard]] Mesh load_gltf(const std::filesystem::path& path, const MeshLoadOptions& options = {});

// The same from the file's bytes; `source` names it in errors and is where relative references (mtllib,
// map_Kd, glTF buffer and image URIs) are resolved. A glTF is read as GLB when it starts with "glTF".
// External glTF buffers must be regular files no larger than max_mesh_file_bytes.
[[nodiscard]] Mesh parse_obj(std::string_view text, const std::filesystem::path& source,
                             const MeshLoadOptions& options = {});
[[nodiscard]] Mesh parse_gltf(std::span<const unsigned char> bytes, const std::filesystem::path& source,
                              const MeshLoadOptions& options = {});

// Mesh, material and glTF buffer files larger than this are refused before they are read.
inline constexpr std::uintmax_t max_mesh_file_bytes = std::uintmax_t{1} << 30;

// Checks sizes (normals/uvs empty or 3xV/2xV), finite positions/normals/uvs, triangle and part indices in
// range, no degenerate index triples (a, a, b). Throws Error "SOURCE: what is wrong (entry)".
void validate_mesh(const Mesh& mesh, const std::filesystem::path& source);

// Writes a Wavefront OBJ (v, vt, vn, one g per part, triangles) atomically. Triangles in no part go in a
// group "default". For inspection in other tools and for test fixtures.
void save_obj(const std::filesystem::path& path, const Mesh& mesh);

} // namespace facedrive::head

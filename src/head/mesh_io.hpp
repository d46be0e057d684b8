// Reading head meshes into head::Mesh: Wavefront OBJ (v/vt/vn, triangles, quads and larger polygons
// fan-split, g/o/usemtl -> MeshPart, mtllib Kd and map_Kd) and glTF 2.0 (.gltf / .glb, all triangle
// primitives of the default scene with their node transforms, baseColorTexture when present).
// Every loaded mesh is validated (validate_mesh) and has normals (from the file or computed).
#pragma once

#include "head/mesh.hpp"

#include <filesystem>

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

// Checks sizes (normals/uvs empty or 3xV/2xV), finite positions/normals/uvs, triangle and part indices in
// range, no degenerate index triples (a, a, b). Throws Error "SOURCE: what is wrong (entry)".
void validate_mesh(const Mesh& mesh, const std::filesystem::path& source);

// Writes a Wavefront OBJ (v, vt, vn, one g per part, triangles) atomically. Triangles in no part go in a
// group "default". For inspection in other tools and for test fixtures.
void save_obj(const std::filesystem::path& path, const Mesh& mesh);

} // namespace facedrive::head

// Internal: accumulates vertices, polygons (fan-split into triangles) and named parts while a mesh file
// is read, then packs them into a head::Mesh.
#pragma once

#include "head/mesh.hpp"
#include "head/mesh_io.hpp"

#include <map>
#include <span>
#include <string>
#include <vector>

namespace facedrive::head::detail
{

class MeshBuilder
{
public:
    void add_vertex(const Eigen::Vector3f& position);
    [[nodiscard]] std::size_t vertex_count() const noexcept { return positions_.size(); }
    void set_uv_once(std::uint32_t vertex, const Eigen::Vector2f& uv);         // first one wins (UV seams)
    void set_normal_once(std::uint32_t vertex, const Eigen::Vector3f& normal); // first one wins
    // Fan-splits polygon `corners` (>= 3, counter-clockwise) into triangles of part `part`.
    void add_polygon(std::span<const std::uint32_t> corners, const std::string& part,
                     const std::string& material);
    [[nodiscard]] Mesh finish(bool keep_uvs, bool keep_normals);

private:
    std::vector<Eigen::Vector3f> positions_;
    std::vector<Eigen::Vector2f> uvs_;
    std::vector<Eigen::Vector3f> normals_;
    std::vector<bool> has_uv_, has_normal_;
    std::vector<std::uint32_t> triangles_; // 3 per triangle
    std::map<std::string, std::size_t> part_index_;
    std::vector<MeshPart> parts_;
};

// The whole file, refused (Error naming it) when missing, not a regular file (a device or FIFO would
// never end) or larger than max_mesh_file_bytes.
[[nodiscard]] std::string read_mesh_file(const std::filesystem::path& path);

// Validates (validate_mesh) and computes normals as `options` ask; shared by the OBJ and glTF readers.
void finish_mesh(Mesh& mesh, const std::filesystem::path& source, const MeshLoadOptions& options);

} // namespace facedrive::head::detail

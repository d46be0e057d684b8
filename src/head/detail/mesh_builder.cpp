#include "head/detail/mesh_builder.hpp"

#include "core/error.hpp"
#include "head/mesh_geometry.hpp"

#include <fstream>

namespace facedrive::head::detail
{

void MeshBuilder::add_vertex(const Eigen::Vector3f& position)
{
    positions_.push_back(position);
    uvs_.emplace_back(0.f, 0.f);
    normals_.emplace_back(0.f, 0.f, 0.f);
    has_uv_.push_back(false);
    has_normal_.push_back(false);
}

void MeshBuilder::set_uv_once(std::uint32_t vertex, const Eigen::Vector2f& uv)
{
    if (!has_uv_[vertex])
    {
        uvs_[vertex] = uv;
        has_uv_[vertex] = true;
    }
}

void MeshBuilder::set_normal_once(std::uint32_t vertex, const Eigen::Vector3f& normal)
{
    if (!has_normal_[vertex])
    {
        normals_[vertex] = normal;
        has_normal_[vertex] = true;
    }
}

void MeshBuilder::add_polygon(std::span<const std::uint32_t> corners, const std::string& part,
                              const std::string& material)
{
    auto [it, inserted] = part_index_.try_emplace(part, parts_.size());
    if (inserted)
    {
        MeshPart p;
        p.name = part;
        p.material = material;
        parts_.push_back(std::move(p));
    }
    MeshPart& target = parts_[it->second];
    for (std::size_t i = 1; i + 1 < corners.size(); ++i)
    {
        target.triangles.push_back(static_cast<std::uint32_t>(triangles_.size() / 3));
        triangles_.push_back(corners[0]);
        triangles_.push_back(corners[i]);
        triangles_.push_back(corners[i + 1]);
    }
}

Mesh MeshBuilder::finish(bool keep_uvs, bool keep_normals)
{
    Mesh mesh;
    const auto v = static_cast<Eigen::Index>(positions_.size());
    mesh.positions.resize(3, v);
    for (Eigen::Index i = 0; i < v; ++i)
    {
        mesh.positions.col(i) = positions_[static_cast<std::size_t>(i)];
    }
    if (keep_uvs)
    {
        mesh.uvs.resize(2, v);
        for (Eigen::Index i = 0; i < v; ++i)
        {
            mesh.uvs.col(i) = uvs_[static_cast<std::size_t>(i)];
        }
    }
    if (keep_normals)
    {
        mesh.normals.resize(3, v);
        for (Eigen::Index i = 0; i < v; ++i)
        {
            mesh.normals.col(i) = normals_[static_cast<std::size_t>(i)].normalized();
        }
    }
    mesh.triangles = Eigen::Map<const Eigen::Matrix<std::uint32_t, 3, Eigen::Dynamic>>(
        triangles_.data(), 3, static_cast<Eigen::Index>(triangles_.size() / 3));
    mesh.parts = std::move(parts_);
    update_part_vertices(mesh);
    return mesh;
}

std::string read_mesh_file(const std::filesystem::path& path)
{
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (ec || !std::filesystem::exists(status))
    {
        throw Error("cannot open mesh file " + path.string() + " (no such file)");
    }
    if (!std::filesystem::is_regular_file(status))
    {
        throw Error("cannot read mesh file " + path.string() + ": not a regular file");
    }
    const auto size = std::filesystem::file_size(path, ec);
    if (ec || size > max_mesh_file_bytes)
    {
        throw Error("cannot read mesh file " + path.string() + ": larger than " +
                    std::to_string(max_mesh_file_bytes >> 20) + " MiB");
    }
    std::ifstream in(path, std::ios::binary);
    std::string text(static_cast<std::size_t>(size), '\0');
    if (!in || !in.read(text.data(), static_cast<std::streamsize>(size)))
    {
        throw Error("cannot read mesh file " + path.string() + " (not readable)");
    }
    return text;
}

void finish_mesh(Mesh& mesh, const std::filesystem::path& source, const MeshLoadOptions& options)
{
    if (!options.keep_file_normals)
    {
        mesh.normals.resize(3, 0);
    }
    validate_mesh(mesh, source);
    if (mesh.normals.cols() == 0 && options.compute_missing_normals)
    {
        compute_normals(mesh);
    }
}

} // namespace facedrive::head::detail

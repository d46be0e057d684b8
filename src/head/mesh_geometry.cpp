#include "head/mesh_geometry.hpp"

#include <algorithm>
#include <numeric>

namespace facedrive::head
{

void compute_normals(const Eigen::Matrix3Xf& positions,
                     const Eigen::Matrix<std::uint32_t, 3, Eigen::Dynamic>& triangles,
                     Eigen::Matrix3Xf& normals)
{
    normals.setZero(3, positions.cols());
    for (Eigen::Index t = 0; t < triangles.cols(); ++t)
    {
        const auto a = triangles(0, t), b = triangles(1, t), c = triangles(2, t);
        const Eigen::Vector3f n =
            (positions.col(b) - positions.col(a)).cross(positions.col(c) - positions.col(a));
        normals.col(a) += n;
        normals.col(b) += n;
        normals.col(c) += n;
    }
    for (Eigen::Index i = 0; i < normals.cols(); ++i)
    {
        const float length = normals.col(i).norm();
        if (length > 0.f)
        {
            normals.col(i) /= length;
        }
        else
        {
            normals.col(i) = Eigen::Vector3f::UnitZ();
        }
    }
}

void compute_normals(Mesh& mesh)
{
    compute_normals(mesh.positions, mesh.triangles, mesh.normals);
}

Eigen::AlignedBox3f bounds(const Eigen::Matrix3Xf& positions)
{
    Eigen::AlignedBox3f box;
    for (Eigen::Index i = 0; i < positions.cols(); ++i)
    {
        box.extend(positions.col(i));
    }
    return box;
}

Eigen::AlignedBox3f bounds(const Mesh& mesh, std::span<const std::uint32_t> vertices)
{
    Eigen::AlignedBox3f box;
    for (const auto v : vertices)
    {
        box.extend(mesh.positions.col(v));
    }
    return box;
}

const MeshPart* find_part(const Mesh& mesh, std::string_view name)
{
    for (const auto& part : mesh.parts)
    {
        if (part.name == name)
        {
            return &part;
        }
    }
    return nullptr;
}

namespace
{
std::uint32_t find_root(std::vector<std::uint32_t>& parent, std::uint32_t x)
{
    while (parent[x] != x)
    {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    return x;
}
} // namespace

std::vector<std::vector<std::uint32_t>> connected_components(const Mesh& mesh,
                                                             std::span<const std::uint32_t> triangles)
{
    const auto v = mesh.vertex_count();
    std::vector<std::uint32_t> parent(v);
    std::iota(parent.begin(), parent.end(), 0u);
    std::vector<bool> used(v, false);
    auto visit = [&](Eigen::Index t)
    {
        const auto a = mesh.triangles(0, t);
        used[a] = true;
        for (int k = 1; k < 3; ++k)
        {
            const auto b = mesh.triangles(k, t);
            used[b] = true;
            parent[find_root(parent, b)] = find_root(parent, a);
        }
    };
    if (triangles.empty())
    {
        for (Eigen::Index t = 0; t < mesh.triangles.cols(); ++t)
        {
            visit(t);
        }
    }
    else
    {
        for (const auto t : triangles)
        {
            visit(static_cast<Eigen::Index>(t));
        }
    }
    std::vector<std::vector<std::uint32_t>> by_root(v);
    for (std::uint32_t i = 0; i < v; ++i)
    {
        if (used[i])
        {
            by_root[find_root(parent, i)].push_back(i);
        }
    }
    std::vector<std::vector<std::uint32_t>> components;
    for (auto& c : by_root)
    {
        if (!c.empty())
        {
            components.push_back(std::move(c));
        }
    }
    std::stable_sort(components.begin(), components.end(),
                     [](const auto& a, const auto& b) { return a.size() > b.size(); });
    return components;
}

void update_part_vertices(Mesh& mesh)
{
    for (auto& part : mesh.parts)
    {
        part.vertices.clear();
        for (const auto t : part.triangles)
        {
            for (int k = 0; k < 3; ++k)
            {
                part.vertices.push_back(mesh.triangles(k, t));
            }
        }
        std::sort(part.vertices.begin(), part.vertices.end());
        part.vertices.erase(std::unique(part.vertices.begin(), part.vertices.end()), part.vertices.end());
    }
}

void transform_mesh(Mesh& mesh, const Eigen::Matrix3f& linear, const Eigen::Vector3f& offset)
{
    mesh.positions = (linear * mesh.positions).colwise() + offset;
    if (mesh.normals.cols() > 0)
    {
        const Eigen::Matrix3f normal_matrix = linear.inverse().transpose();
        mesh.normals = normal_matrix * mesh.normals;
        mesh.normals.colwise().normalize();
    }
    if (linear.determinant() < 0.f)
    {
        mesh.triangles.row(1).swap(mesh.triangles.row(2)); // keep counter-clockwise from outside
    }
}

Eigen::Vector3f surface_point(const Eigen::Matrix3Xf& positions,
                              const Eigen::Matrix<std::uint32_t, 3, Eigen::Dynamic>& triangles,
                              std::uint32_t triangle, const Eigen::Vector3f& barycentric)
{
    return barycentric[0] * positions.col(triangles(0, triangle)) +
           barycentric[1] * positions.col(triangles(1, triangle)) +
           barycentric[2] * positions.col(triangles(2, triangle));
}

} // namespace facedrive::head

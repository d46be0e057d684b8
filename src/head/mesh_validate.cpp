#include "core/error.hpp"
#include "head/mesh_io.hpp"

#include <cmath>

namespace facedrive::head
{
namespace
{
template <typename M>
void check_finite(const M& matrix, const char* what, const std::filesystem::path& source)
{
    for (Eigen::Index i = 0; i < matrix.cols(); ++i)
    {
        if (!matrix.col(i).allFinite())
        {
            throw Error(source.string() + ": " + what + " of vertex " + std::to_string(i) + " is not finite");
        }
    }
}
} // namespace

void validate_mesh(const Mesh& mesh, const std::filesystem::path& source)
{
    const auto v = mesh.positions.cols();
    const std::string name = source.string();
    if (v == 0 || mesh.triangles.cols() == 0)
    {
        throw Error(name + ": mesh has no " + (v == 0 ? "vertices" : "triangles"));
    }
    if (mesh.normals.cols() != 0 && mesh.normals.cols() != v)
    {
        throw Error(name + ": " + std::to_string(mesh.normals.cols()) + " normals for " + std::to_string(v) +
                    " vertices");
    }
    if (mesh.uvs.cols() != 0 && mesh.uvs.cols() != v)
    {
        throw Error(name + ": " + std::to_string(mesh.uvs.cols()) + " UVs for " + std::to_string(v) +
                    " vertices");
    }
    check_finite(mesh.positions, "position", source);
    check_finite(mesh.normals, "normal", source);
    check_finite(mesh.uvs, "UV", source);
    for (Eigen::Index t = 0; t < mesh.triangles.cols(); ++t)
    {
        const auto tri = mesh.triangles.col(t);
        for (int k = 0; k < 3; ++k)
        {
            if (tri[k] >= static_cast<std::uint32_t>(v))
            {
                throw Error(name + ": triangle " + std::to_string(t) + " uses vertex " +
                            std::to_string(tri[k]) + " but the mesh has " + std::to_string(v) + " vertices");
            }
        }
        if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2])
        {
            throw Error(name + ": triangle " + std::to_string(t) + " repeats a vertex (" +
                        std::to_string(tri[0]) + ", " + std::to_string(tri[1]) + ", " +
                        std::to_string(tri[2]) + ")");
        }
    }
    for (const auto& part : mesh.parts)
    {
        for (const auto t : part.triangles)
        {
            if (t >= mesh.triangles.cols())
            {
                throw Error(name + ": part '" + part.name + "' lists triangle " + std::to_string(t) + " of " +
                            std::to_string(mesh.triangles.cols()));
            }
        }
        for (const auto i : part.vertices)
        {
            if (i >= static_cast<std::uint32_t>(v))
            {
                throw Error(name + ": part '" + part.name + "' lists vertex " + std::to_string(i) + " of " +
                            std::to_string(v));
            }
        }
    }
}

} // namespace facedrive::head

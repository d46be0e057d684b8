#include "head/mesh_io.hpp"

#include "core/atomic_output.hpp"
#include "core/error.hpp"

#include <iomanip>

namespace facedrive::head
{

Mesh load_mesh(const std::filesystem::path& path, const MeshLoadOptions& options)
{
    std::string ext = path.extension().string();
    for (auto& c : ext)
    {
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    }
    if (ext == ".obj")
    {
        return load_obj(path, options);
    }
    if (ext == ".gltf" || ext == ".glb")
    {
        return load_gltf(path, options);
    }
    throw Error("cannot read mesh " + path.string() + ": unknown extension '" + ext +
                "' (expected .obj, .gltf or .glb)");
}

void save_obj(const std::filesystem::path& path, const Mesh& mesh)
{
    write_file_atomically(path,
                          [&](std::ostream& out)
                          {
                              out << "# written by facedrive\n" << std::setprecision(9);
                              for (Eigen::Index i = 0; i < mesh.positions.cols(); ++i)
                              {
                                  out << "v " << mesh.positions(0, i) << ' ' << mesh.positions(1, i) << ' '
                                      << mesh.positions(2, i) << '\n';
                              }
                              const bool uvs = mesh.uvs.cols() == mesh.positions.cols();
                              const bool normals = mesh.normals.cols() == mesh.positions.cols();
                              for (Eigen::Index i = 0; uvs && i < mesh.uvs.cols(); ++i)
                              {
                                  out << "vt " << mesh.uvs(0, i) << ' ' << mesh.uvs(1, i) << '\n';
                              }
                              for (Eigen::Index i = 0; normals && i < mesh.normals.cols(); ++i)
                              {
                                  out << "vn " << mesh.normals(0, i) << ' ' << mesh.normals(1, i) << ' '
                                      << mesh.normals(2, i) << '\n';
                              }
                              auto corner = [&](std::uint32_t v)
                              {
                                  const auto n = v + 1;
                                  out << ' ' << n;
                                  if (uvs || normals)
                                  {
                                      out << '/';
                                      if (uvs)
                                      {
                                          out << n;
                                      }
                                      if (normals)
                                      {
                                          out << '/' << n;
                                      }
                                  }
                              };
                              auto face = [&](std::uint32_t t)
                              {
                                  out << 'f';
                                  for (int k = 0; k < 3; ++k)
                                  {
                                      corner(mesh.triangles(k, t));
                                  }
                                  out << '\n';
                              };
                              std::vector<bool> written(mesh.triangle_count(), false);
                              for (const auto& part : mesh.parts)
                              {
                                  out << "g " << part.name << '\n';
                                  for (const auto t : part.triangles)
                                  {
                                      face(t);
                                      written[t] = true;
                                  }
                              }
                              bool header = false;
                              for (std::uint32_t t = 0; t < mesh.triangle_count(); ++t)
                              {
                                  if (!written[t])
                                  {
                                      if (!header)
                                      {
                                          out << "g default\n";
                                          header = true;
                                      }
                                      face(t);
                                  }
                              }
                          });
}

} // namespace facedrive::head

// facedrive head-info: what a head description says about its mesh (counts, parts, FDPs, FAPUs).
#include "app/subcommand.hpp"
#include "core/error.hpp"
#include "head/head_description.hpp"
#include "head/mesh_geometry.hpp"
#include "mpeg4/fapu.hpp"
#include "mpeg4/fdp_table.hpp"

#include <iomanip>
#include <iostream>

namespace facedrive::app
{
namespace
{
int run_head_info(const std::string& path)
{
    const auto description = head::load_head_description(path);
    const auto mesh = head::load_head_mesh(description);
    std::cout << "head " << (description.name.empty() ? path : description.name) << "\n"
              << "  mesh " << description.mesh.generic_string() << ": " << mesh.vertex_count()
              << " vertices, " << mesh.triangle_count() << " triangles, " << mesh.parts.size()
              << " mesh parts, " << (mesh.uvs.cols() > 0 ? "UVs" : "no UVs") << ", texture "
              << (!mesh.diffuse_texture.empty() ? mesh.diffuse_texture.filename().string()
                                                : (mesh.embedded_texture.empty() ? "none" : "embedded"))
              << "\n  unit " << description.frame.metres_per_unit << " m; gaze (+Z) = model "
              << description.frame.rotation.row(2) << ", up (+Y) = model "
              << description.frame.rotation.row(1) << "\n";
    std::cout << "  parts:\n";
    for (const char* name : head::canonical_part_names)
    {
        const auto vertices = head::part_vertices(description, mesh, name);
        std::cout << "    " << std::left << std::setw(14) << name << std::right
                  << (vertices.empty() ? std::string("-") : std::to_string(vertices.size()) + " vertices")
                  << "\n";
    }
    std::cout << "  FDPs known: " << description.fdps.size() << " of " << mpeg4::fdp_table().size() << "\n";
    std::string group, line, missing;
    for (const auto& info : mpeg4::fdp_table())
    {
        const std::string name(info.name);
        (description.fdps.count(name) != 0 ? line : missing) += name + " ";
    }
    std::cout << "    placed: " << line << "\n    missing: " << missing << "\n";
    try
    {
        const auto fapu = head::measure_head_fapu(description, mesh);
        const double m = description.frame.metres_per_unit * 1000.0;
        std::cout << std::fixed << std::setprecision(3) << "  FAPU reference distances (model units / mm):\n"
                  << "    IRISD0 " << fapu.irisd0 << " / " << fapu.irisd0 * m << "\n"
                  << "    ES0    " << fapu.es0 << " / " << fapu.es0 * m << "\n"
                  << "    ENS0   " << fapu.ens0 << " / " << fapu.ens0 * m << "\n"
                  << "    MNS0   " << fapu.mns0 << " / " << fapu.mns0 * m << "\n"
                  << "    MW0    " << fapu.mw0 << " / " << fapu.mw0 * m << "\n";
    }
    catch (const Error& e)
    {
        std::cout << "  FAPUs: cannot be measured: " << e.what() << "\n";
    }
    return 0;
}

const Registration registration{Subcommand{
    "head-info", "Show a head description: mesh counts, parts, known FDPs and FAPUs",
    [](CLI::App& app)
    {
        auto path = std::make_shared<std::string>();
        app.add_option("head", *path, "head description (JSON)")->required()->check(CLI::ExistingFile);
        return std::function<int()>([path] { return run_head_info(*path); });
    },
    320}};
} // namespace
} // namespace facedrive::app
